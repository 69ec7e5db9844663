# The gripper emulator: a CANopen CiA 402 slave. The library runs in unit tests on the in-memory
# bus; the program `edgegrasp-gripper-sim` runs it on a SocketCAN interface (HIL, developers).
add_library(edgegrasp_hal_gripper_emu
  src/object_dictionary.cpp
  src/eds.cpp
  src/dbc.cpp
  src/drive_model.cpp
  src/gripper_node.cpp)
add_library(edgegrasp::hal_gripper_emu ALIAS edgegrasp_hal_gripper_emu)
target_include_directories(edgegrasp_hal_gripper_emu PUBLIC include)
target_link_libraries(edgegrasp_hal_gripper_emu PUBLIC edgegrasp::hal_canopen PRIVATE edgegrasp::warnings)
