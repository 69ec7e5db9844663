edgegrasp_add_test(hal_gripper_ctl_test SOURCES gripper_ctl_test.cpp
                   LIBS edgegrasp::gripper_ctl_session edgegrasp::hal_gripper_emu edgegrasp::hal_sim)
