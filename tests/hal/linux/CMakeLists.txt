edgegrasp_add_test(hal_yuyv_to_rgb_test SOURCES yuyv_to_rgb_test.cpp LIBS edgegrasp::hal_linux)
edgegrasp_add_test(hal_mjpeg_decoder_test SOURCES mjpeg_decoder_test.cpp LIBS edgegrasp::hal_linux)
if(EDGEGRASP_HAL_MJPEG)
  target_compile_definitions(hal_mjpeg_decoder_test PRIVATE EDGEGRASP_HAL_HAVE_MJPEG)
  target_link_libraries(hal_mjpeg_decoder_test PRIVATE PkgConfig::TURBOJPEG)
endif()
# The device tests need a real vcan interface / V4L2 device: the HIL VM runs them with
# EDGEGRASP_CAN_IFACE=vcan0 and EDGEGRASP_V4L2_DEVICE=/dev/videoN; elsewhere only their error
# paths run and the device cases are reported as skipped.
edgegrasp_add_test(hal_socketcan_bus_test SOURCES socketcan_bus_test.cpp LIBS edgegrasp::hal_linux)
edgegrasp_add_test(hal_v4l2_camera_test SOURCES v4l2_camera_test.cpp LIBS edgegrasp::hal_linux)
