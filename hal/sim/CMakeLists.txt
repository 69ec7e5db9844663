add_library(edgegrasp_hal_sim
  src/memory_can_bus.cpp
  src/ppm_image.cpp
  src/file_camera.cpp
  src/scene_camera.cpp)
add_library(edgegrasp::hal_sim ALIAS edgegrasp_hal_sim)
target_include_directories(edgegrasp_hal_sim PUBLIC include)
# The synthetic scene camera wraps the scene generator (sim/, the top-level simulation data).
target_link_libraries(edgegrasp_hal_sim PUBLIC edgegrasp::hal edgegrasp::scenes
                      PRIVATE edgegrasp::warnings)

