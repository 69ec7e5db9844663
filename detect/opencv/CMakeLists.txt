# edgegrasp::detect_opencv: one ONNX graph on OpenCV DNN over detect::Tensor (onnx_graph.hpp), the
# one wrapper of the server's OpenCV backend and the edge's LOCAL detector. Only where OpenCV DNN
# is found (host builds; the cross sysroots have none, and the edge then builds without LOCAL).
find_package(OpenCV 4 QUIET COMPONENTS core dnn)
if(NOT OpenCV_FOUND)
  message(STATUS "detect: no OpenCV DNN for this target; edgegrasp::detect_opencv is left out")
  return()
endif()
add_library(edgegrasp_detect_opencv src/onnx_graph.cpp)
add_library(edgegrasp::detect_opencv ALIAS edgegrasp_detect_opencv)
target_include_directories(edgegrasp_detect_opencv PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_include_directories(edgegrasp_detect_opencv SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
target_link_libraries(edgegrasp_detect_opencv PUBLIC edgegrasp::detect opencv_core opencv_dnn
                      PRIVATE edgegrasp::warnings)
