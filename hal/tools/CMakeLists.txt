# The step interpreter of edgegrasp-gripper-ctl, without SocketCAN (tests drive it in memory).
add_library(edgegrasp_gripper_ctl_session ctl_session.cpp ctl_commands.cpp)
add_library(edgegrasp::gripper_ctl_session ALIAS edgegrasp_gripper_ctl_session)
target_include_directories(edgegrasp_gripper_ctl_session PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(edgegrasp_gripper_ctl_session PUBLIC edgegrasp::hal_canopen
                                                    PRIVATE edgegrasp::warnings)

# Programs: the gripper emulator and the driver CLI, both on SocketCAN.
find_package(CLI11 REQUIRED)
add_executable(edgegrasp-gripper-sim gripper_sim_main.cpp)
target_link_libraries(edgegrasp-gripper-sim PRIVATE edgegrasp::hal_gripper_emu edgegrasp::hal_linux
                                                    CLI11::CLI11 edgegrasp::warnings)
add_executable(edgegrasp-gripper-ctl gripper_ctl_main.cpp)
target_link_libraries(edgegrasp-gripper-ctl PRIVATE edgegrasp::gripper_ctl_session
                                                    edgegrasp::hal_linux CLI11::CLI11
                                                    edgegrasp::warnings)
add_executable(edgegrasp-gripper-eds gripper_eds_main.cpp)
target_link_libraries(edgegrasp-gripper-eds PRIVATE edgegrasp::hal_gripper_emu edgegrasp::warnings)
# install(): cmake/EdgegraspPackaging.cmake (the packages own what ships).
