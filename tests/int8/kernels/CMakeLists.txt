# int8/kernels: requantisation, the reference kernels and the optimized ones against them
# (random_conv.hpp: the random convolutions and ADDs they share, drawn with test_support's Rng).
edgegrasp_add_test(int8_requantize_test SOURCES requantize_test.cpp
                   LIBS edgegrasp::int8_kernels edgegrasp::test_support)
edgegrasp_add_test(int8_reference_kernels_test SOURCES reference_conv2d_test.cpp
                   reference_add_test.cpp
                   LIBS edgegrasp::int8_kernels edgegrasp::test_support)
edgegrasp_add_test(int8_optimized_conv2d_test SOURCES optimized_conv2d_test.cpp
                   LIBS edgegrasp::int8_kernels edgegrasp::test_support)
edgegrasp_add_test(int8_optimized_add_test SOURCES optimized_add_test.cpp
                   LIBS edgegrasp::int8_kernels edgegrasp::test_support)
# The armhf toolchain targets -mfpu=neon-vfpv4, so GCC contracts a*b+c in float test code into
# VFMA, which a Cortex-A9 (VFPv3) lacks: SIGILL under QEMU_CPU=cortex-a9. The kernels are integer;
# only this test's float checks need it. (Reported to the toolchain's owner.)
if(CMAKE_SYSTEM_PROCESSOR MATCHES "^arm" AND NOT CMAKE_SYSTEM_PROCESSOR MATCHES "^arm64")
  target_compile_options(int8_reference_kernels_test PRIVATE -ffp-contract=off)
endif()
