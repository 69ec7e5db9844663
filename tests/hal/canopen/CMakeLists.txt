edgegrasp_add_test(hal_canopen_sdo_client_test SOURCES sdo_client_test.cpp
                   LIBS edgegrasp::hal_canopen edgegrasp::hal_sim edgegrasp::test_support)
edgegrasp_add_test(hal_canopen_pdo_mapping_test SOURCES pdo_mapping_test.cpp LIBS edgegrasp::hal_canopen)
edgegrasp_add_test(hal_canopen_bringup_script_test SOURCES bringup_script_test.cpp
                   LIBS edgegrasp::hal_canopen edgegrasp::hal_sim edgegrasp::test_support)
edgegrasp_add_test(hal_canopen_cia402_enabler_test SOURCES cia402_enabler_test.cpp
                   LIBS edgegrasp::hal_canopen)
edgegrasp_add_test(hal_canopen_motion_command_test SOURCES motion_command_test.cpp
                   LIBS edgegrasp::hal_canopen edgegrasp::hal_sim edgegrasp::test_support)
edgegrasp_add_test(hal_canopen_supervisor_test SOURCES supervisor_test.cpp
                   LIBS edgegrasp::hal_canopen)
edgegrasp_add_test(hal_canopen_gripper_driver_test SOURCES gripper_driver_test.cpp
                   LIBS edgegrasp::hal_canopen edgegrasp::hal_sim edgegrasp::test_support)
