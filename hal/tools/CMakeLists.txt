# Programs: the gripper emulator and the driver CLI, both on SocketCAN.
find_package(CLI11 REQUIRED)
add_executable(edgegrasp-gripper-sim gripper_sim_main.cpp)
target_link_libraries(edgegrasp-gripper-sim PRIVATE edgegrasp::hal_gripper_emu edgegrasp::hal_linux
                                                    CLI11::CLI11 edgegrasp::warnings)
add_executable(edgegrasp-gripper-ctl gripper_ctl_main.cpp)
target_link_libraries(edgegrasp-gripper-ctl PRIVATE edgegrasp::hal_canopen edgegrasp::hal_linux
                                                    CLI11::CLI11 edgegrasp::warnings)
install(TARGETS edgegrasp-gripper-sim edgegrasp-gripper-ctl RUNTIME DESTINATION bin)
