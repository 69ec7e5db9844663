add_library(edgegrasp_hal_sim
  src/memory_can_bus.cpp
  src/ppm_image.cpp
  src/file_camera.cpp)
add_library(edgegrasp::hal_sim ALIAS edgegrasp_hal_sim)
target_include_directories(edgegrasp_hal_sim PUBLIC include)
target_link_libraries(edgegrasp_hal_sim PUBLIC edgegrasp::hal PRIVATE edgegrasp::warnings)

# The synthetic scene camera wraps the scene generator (hal/sim/scene) when it is part of the tree.
if(TARGET edgegrasp_scenes)
  target_sources(edgegrasp_hal_sim PRIVATE src/scene_camera.cpp)
  target_link_libraries(edgegrasp_hal_sim PUBLIC edgegrasp::scenes)
  target_compile_definitions(edgegrasp_hal_sim PUBLIC EDGEGRASP_HAL_HAVE_SCENE_CAMERA)
endif()
