# Synthetic table-top scenes with analytic grasp rectangles (std only: cross-builds for the edge).
add_library(edgegrasp_scenes
  src/geometry.cpp
  src/shapes.cpp
  src/grasp_sampler.cpp
  src/table_texture.cpp
  src/scene.cpp
  src/cornell_io.cpp)
add_library(edgegrasp::scenes ALIAS edgegrasp_scenes)
target_include_directories(edgegrasp_scenes PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_compile_features(edgegrasp_scenes PUBLIC cxx_std_20)
target_link_libraries(edgegrasp_scenes PRIVATE edgegrasp::warnings)

# The dataset writer is a host tool: it needs OpenCV for PNG files, so it exists only where
# OpenCV is found (never in the cross builds).
if(NOT CMAKE_CROSSCOMPILING)
  find_package(OpenCV QUIET COMPONENTS core imgproc imgcodecs)
  if(OpenCV_FOUND)
    add_executable(edgegrasp-scenes tools/edgegrasp_scenes.cpp tools/cornell_writer.cpp)
    target_include_directories(edgegrasp-scenes SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
    target_link_libraries(edgegrasp-scenes PRIVATE edgegrasp::scenes ${OpenCV_LIBS}
                                                   edgegrasp::warnings)
  endif()
endif()
