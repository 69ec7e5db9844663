add_library(edgegrasp_hal_sim
  src/memory_can_bus.cpp
  src/ppm_image.cpp
  src/file_camera.cpp)
add_library(edgegrasp::hal_sim ALIAS edgegrasp_hal_sim)
target_include_directories(edgegrasp_hal_sim PUBLIC include)
target_link_libraries(edgegrasp_hal_sim PUBLIC edgegrasp::hal PRIVATE edgegrasp::warnings)
