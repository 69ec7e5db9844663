# Linux backends: SocketCAN and V4L2. MJPEG decoding needs libturbojpeg (host builds have it;
# cross builds without an arm64 libturbojpeg capture YUYV only).
find_package(PkgConfig QUIET)
if(PkgConfig_FOUND)
  pkg_check_modules(TURBOJPEG QUIET IMPORTED_TARGET GLOBAL libturbojpeg)
endif()
option(EDGEGRASP_HAL_MJPEG "Decode MJPEG V4L2 frames with libturbojpeg" ${TURBOJPEG_FOUND})

add_library(edgegrasp_hal_linux
  src/socketcan_bus.cpp
  src/yuyv_to_rgb.cpp
  src/mjpeg_decoder.cpp
  src/v4l2_camera.cpp)
add_library(edgegrasp::hal_linux ALIAS edgegrasp_hal_linux)
target_include_directories(edgegrasp_hal_linux PUBLIC include)
target_link_libraries(edgegrasp_hal_linux PUBLIC edgegrasp::hal PRIVATE edgegrasp::warnings)
if(EDGEGRASP_HAL_MJPEG)
  if(NOT TURBOJPEG_FOUND)
    message(FATAL_ERROR "EDGEGRASP_HAL_MJPEG=ON but libturbojpeg was not found (libturbojpeg0-dev)")
  endif()
  target_compile_definitions(edgegrasp_hal_linux PRIVATE EDGEGRASP_HAL_HAVE_MJPEG)
  target_link_libraries(edgegrasp_hal_linux PRIVATE PkgConfig::TURBOJPEG)
endif()
