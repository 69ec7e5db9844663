# HAL unit tests; `ctest -L hal` selects all of them (this folder and its subfolders).
set_property(DIRECTORY APPEND PROPERTY LABELS hal)

edgegrasp_add_test(hal_can_frame_test SOURCES can_frame_test.cpp LIBS edgegrasp::hal)
edgegrasp_add_test(hal_memory_can_bus_test SOURCES memory_can_bus_test.cpp LIBS edgegrasp::hal_sim)
edgegrasp_add_test(hal_ppm_image_test SOURCES ppm_image_test.cpp LIBS edgegrasp::hal_sim)
edgegrasp_add_test(hal_file_camera_test SOURCES file_camera_test.cpp LIBS edgegrasp::hal_sim)
edgegrasp_add_test(hal_scene_camera_test SOURCES scene_camera_test.cpp LIBS edgegrasp::hal_sim)
foreach(t IN ITEMS canopen linux emulator tools)
  add_subdirectory(${t})
endforeach()
