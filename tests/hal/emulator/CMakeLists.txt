edgegrasp_add_test(hal_gripper_node_test SOURCES gripper_node_test.cpp
                   LIBS edgegrasp::hal_gripper_emu edgegrasp::hal_sim)
edgegrasp_add_test(hal_driver_emulator_test SOURCES driver_emulator_test.cpp
                   LIBS edgegrasp::hal_gripper_emu edgegrasp::hal_canopen edgegrasp::hal_sim)
edgegrasp_add_test(hal_gripper_eds_test SOURCES eds_test.cpp
                   LIBS edgegrasp::hal_gripper_emu edgegrasp::hal_sim)
