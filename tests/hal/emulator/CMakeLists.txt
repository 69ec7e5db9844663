edgegrasp_add_test(hal_gripper_node_test SOURCES gripper_node_test.cpp
                   LIBS edgegrasp::hal_gripper_emu edgegrasp::hal_sim)
edgegrasp_add_test(hal_driver_emulator_test SOURCES driver_emulator_test.cpp
                   LIBS edgegrasp::hal_gripper_emu edgegrasp::hal_canopen edgegrasp::hal_sim)
edgegrasp_add_test(hal_gripper_eds_test SOURCES eds_test.cpp
                   LIBS edgegrasp::hal_gripper_emu edgegrasp::hal_sim)
edgegrasp_add_test(hal_gripper_dbc_test SOURCES dbc_test.cpp
                   LIBS edgegrasp::hal_gripper_emu edgegrasp::hal_canopen edgegrasp::hal_sim)
# The DBC read by a third-party tool (canmatrix, Debian python3-canmatrix): decodes the frames of
# dbc_move.frames into named signals. Skips (77) when canmatrix is not installed.
find_program(EDGEGRASP_SYSTEM_PYTHON3 NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(NOT EDGEGRASP_SYSTEM_PYTHON3)
  find_program(EDGEGRASP_SYSTEM_PYTHON3 NAMES python3)
endif()
if(EDGEGRASP_SYSTEM_PYTHON3)
  add_test(NAME hal_gripper_dbc_canmatrix
           COMMAND ${EDGEGRASP_SYSTEM_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/dbc_decode_test.py
                   ${PROJECT_SOURCE_DIR}/hal/emulator/edgegrasp-gripper.dbc
                   ${CMAKE_CURRENT_SOURCE_DIR}/dbc_move.frames)
  set_tests_properties(hal_gripper_dbc_canmatrix PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 120)
endif()
