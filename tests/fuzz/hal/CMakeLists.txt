edgegrasp_add_fuzzer(hal_ppm_fuzzer SOURCES ppm_fuzzer.cpp LIBS edgegrasp::hal_sim)
edgegrasp_add_fuzzer(hal_canopen_fuzzer SOURCES canopen_fuzzer.cpp
                     LIBS edgegrasp::hal_canopen edgegrasp::hal_gripper_emu edgegrasp::hal_sim)
