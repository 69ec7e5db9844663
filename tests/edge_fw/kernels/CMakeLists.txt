# edge_fw/kernels: requantisation, the reference kernels and the optimized ones against them
# (random_conv.hpp: the random convolutions and ADDs they share, drawn with test_support's Rng).
edgegrasp_add_test(edge_fw_requantize_test SOURCES requantize_test.cpp
                   LIBS edgegrasp::edge_fw_kernels edgegrasp::test_support)
edgegrasp_add_test(edge_fw_reference_kernels_test SOURCES reference_conv2d_test.cpp
                   reference_add_test.cpp
                   LIBS edgegrasp::edge_fw_kernels edgegrasp::test_support)
edgegrasp_add_test(edge_fw_optimized_conv2d_test SOURCES optimized_conv2d_test.cpp
                   LIBS edgegrasp::edge_fw_kernels edgegrasp::test_support)
edgegrasp_add_test(edge_fw_optimized_add_test SOURCES optimized_add_test.cpp
                   LIBS edgegrasp::edge_fw_kernels edgegrasp::test_support)
# The armhf toolchain targets -mfpu=neon-vfpv4, so GCC contracts a*b+c in float test code into
# VFMA, which a Cortex-A9 (VFPv3) lacks: SIGILL under QEMU_CPU=cortex-a9. The kernels are integer;
# only this test's float checks need it. (Reported to the toolchain's owner.)
if(CMAKE_SYSTEM_PROCESSOR MATCHES "^arm" AND NOT CMAKE_SYSTEM_PROCESSOR MATCHES "^arm64")
  target_compile_options(edge_fw_reference_kernels_test PRIVATE -ffp-contract=off)
endif()
