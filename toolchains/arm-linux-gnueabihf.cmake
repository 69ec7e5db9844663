# Cross toolchain for 32-bit ARMv7 boards with NEON (hard float). Debian's default armhf ABI has no
# NEON, so the FPU is named explicitly or arm_neon.h fails with "target specific option mismatch".
# `neon` (VFPv3 + NEON), not `neon-vfpv4`: a Cortex-A9 has no VFPv4, and GCC then emits fused
# multiply-adds (vfma) that trap there as illegal instructions (seen under QEMU_CPU=cortex-a9).
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR armv7l)
set(EDGEGRASP_TRIPLE arm-linux-gnueabihf)
set(EDGEGRASP_QEMU qemu-arm)
set(CMAKE_C_FLAGS_INIT "-march=armv7-a -mfpu=neon -mfloat-abi=hard")
set(CMAKE_CXX_FLAGS_INIT "-march=armv7-a -mfpu=neon -mfloat-abi=hard")
include(${CMAKE_CURRENT_LIST_DIR}/cross-common.cmake)
