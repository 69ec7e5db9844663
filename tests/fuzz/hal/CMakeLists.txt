edgegrasp_add_fuzzer(fuzz_hal_ppm SOURCES fuzz_hal_ppm.cpp LIBS edgegrasp::hal_sim)
edgegrasp_add_fuzzer(fuzz_hal_canopen SOURCES fuzz_hal_canopen.cpp
                     LIBS edgegrasp::hal_canopen edgegrasp::hal_gripper_emu edgegrasp::hal_sim)
