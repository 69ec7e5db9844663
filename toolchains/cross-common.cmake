# Shared part of the cross toolchain files; expects EDGEGRASP_TRIPLE and EDGEGRASP_QEMU.
set(CMAKE_C_COMPILER ${EDGEGRASP_TRIPLE}-gcc)
set(CMAKE_CXX_COMPILER ${EDGEGRASP_TRIPLE}-g++)
set(CMAKE_LIBRARY_ARCHITECTURE ${EDGEGRASP_TRIPLE})

# Both roots: /usr/<triple> holds libc and libstdc++, / holds header-only packages (Eigen, Boost)
# and multiarch libraries; the library architecture keeps the host's x86_64 libraries out.
set(CMAKE_FIND_ROOT_PATH /usr/${EDGEGRASP_TRIPLE} /)
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE ONLY)

set(ENV{PKG_CONFIG_LIBDIR} /usr/lib/${EDGEGRASP_TRIPLE}/pkgconfig:/usr/share/pkgconfig)
set(ENV{PKG_CONFIG_PATH} "")

# -E LD_LIBRARY_PATH is required: without it a multiarch libc of the other architecture can be
# picked up by the cross loader and every std::thread spins forever.
set(CMAKE_CROSSCOMPILING_EMULATOR
    ${EDGEGRASP_QEMU};-L;/usr/${EDGEGRASP_TRIPLE};-E;LD_LIBRARY_PATH=/usr/${EDGEGRASP_TRIPLE}/lib)
