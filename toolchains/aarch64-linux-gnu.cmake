# Cross toolchain for 64-bit ARM boards (Raspberry Pi 4/5, Jetson, i.MX8). Tests run under qemu-user.
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR aarch64)
set(EDGEGRASP_TRIPLE aarch64-linux-gnu)
set(EDGEGRASP_QEMU qemu-aarch64)
include(${CMAKE_CURRENT_LIST_DIR}/cross-common.cmake)
