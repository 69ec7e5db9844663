# The grasp detector's C++ half (anchors, proposals, NMS, ROI Align, grasp decoding, the
# two-stage composition over any graph runner) and the rectangle metric; backend-free, so any
# inference library feeds it: the server's backends and the edge's LOCAL scheme.
add_library(edgegrasp_detect
  src/params.cpp
  src/anchors.cpp
  src/box_coder.cpp
  src/nms.cpp
  src/proposals.cpp
  src/roi_align.cpp
  src/grasp_decoder.cpp
  src/rect_metric.cpp
  src/two_stage.cpp
  src/image_tensor.cpp)
add_library(edgegrasp::detect ALIAS edgegrasp_detect)
target_include_directories(edgegrasp_detect PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_compile_features(edgegrasp_detect PUBLIC cxx_std_20)
target_link_libraries(edgegrasp_detect PUBLIC edgegrasp::protocol PRIVATE edgegrasp::warnings)

add_subdirectory(opencv)
add_subdirectory(tools)
