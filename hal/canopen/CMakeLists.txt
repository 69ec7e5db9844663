add_library(edgegrasp_hal_canopen
  src/error.cpp
  src/protocol.cpp
  src/nmt.cpp
  src/emcy.cpp
  src/cia402.cpp
  src/transmitter.cpp
  src/sdo_client.cpp
  src/pdo_mapping.cpp
  src/heartbeat_consumer.cpp
  src/gripper_config.cpp
  src/bringup_script.cpp
  src/cia402_enabler.cpp
  src/motion_command.cpp
  src/supervisor.cpp
  src/gripper_driver.cpp)
add_library(edgegrasp::hal_canopen ALIAS edgegrasp_hal_canopen)
target_include_directories(edgegrasp_hal_canopen PUBLIC include)
target_link_libraries(edgegrasp_hal_canopen PUBLIC edgegrasp::hal PRIVATE edgegrasp::warnings)
