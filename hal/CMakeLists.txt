# The hardware abstraction: interfaces (edgegrasp::hal) and their backends as sibling targets.
#   edgegrasp::hal          Camera, CanBus, Gripper, Clock interfaces + CAN frame text form
#   edgegrasp::hal_sim      in-memory CAN bus (tests), file/image-sequence camera
#   edgegrasp::hal_canopen  CANopen master (NMT, SDO, PDO, heartbeat, EMCY, CiA 402) + gripper driver
#   edgegrasp::hal_linux    SocketCAN and V4L2
#   edgegrasp::hal_gripper_emu  CANopen CiA 402 gripper slave (the emulator's engine)
add_library(edgegrasp_hal src/can_frame.cpp)
add_library(edgegrasp::hal ALIAS edgegrasp_hal)
target_include_directories(edgegrasp_hal PUBLIC include)
target_compile_features(edgegrasp_hal PUBLIC cxx_std_20)
target_link_libraries(edgegrasp_hal PRIVATE edgegrasp::warnings)

foreach(backend IN ITEMS sim canopen linux emulator tools)
  add_subdirectory(${backend})
endforeach()
