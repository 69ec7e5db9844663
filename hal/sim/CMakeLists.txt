# edgegrasp::hal_ppm: the one PPM/PGM reader (standard library only), for the file camera and
# for edge_fw/io (edge_fw may depend on hal; hal may not depend on edge_fw).
add_library(edgegrasp_hal_ppm src/ppm_image.cpp)
add_library(edgegrasp::hal_ppm ALIAS edgegrasp_hal_ppm)
target_include_directories(edgegrasp_hal_ppm PUBLIC include)
target_compile_features(edgegrasp_hal_ppm PUBLIC cxx_std_20)
target_link_libraries(edgegrasp_hal_ppm PRIVATE edgegrasp::warnings)

add_library(edgegrasp_hal_sim
  src/memory_can_bus.cpp
  src/file_camera.cpp
  src/scene_camera.cpp)
add_library(edgegrasp::hal_sim ALIAS edgegrasp_hal_sim)
target_include_directories(edgegrasp_hal_sim PUBLIC include)
# The synthetic scene camera wraps the scene generator (sim/, the top-level simulation data).
target_link_libraries(edgegrasp_hal_sim PUBLIC edgegrasp::hal edgegrasp::hal_ppm edgegrasp::scenes
                      PRIVATE edgegrasp::warnings)

