# Host tools around the detector: they run the exported TorchScript graphs with LibTorch (the
# server's general backends live in server/infer) and read/draw images with OpenCV.
if(NOT DEFINED Torch_FOUND)
  find_package(Torch QUIET)
endif()
find_package(OpenCV 4 QUIET COMPONENTS core imgproc imgcodecs)
if(NOT (Torch_FOUND AND OpenCV_FOUND AND TARGET edgegrasp::scenes))
  message(STATUS "edgegrasp detect tools: need LibTorch, OpenCV and edgegrasp::scenes; skipped")
  return()
endif()

add_library(edgegrasp_detect_tools STATIC
  torch_grasp_detector.cpp
  grasp_dataset.cpp
  rgb_tensor.cpp)
target_include_directories(edgegrasp_detect_tools PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_include_directories(edgegrasp_detect_tools SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
target_link_libraries(edgegrasp_detect_tools
  PUBLIC edgegrasp::detect edgegrasp::scenes ${TORCH_LIBRARIES} ${OpenCV_LIBS}
  PRIVATE edgegrasp::warnings)

add_executable(edgegrasp-detect edgegrasp_detect.cpp)
target_compile_definitions(edgegrasp-detect PRIVATE
  EDGEGRASP_DEFAULT_MODEL_DIR="${PROJECT_SOURCE_DIR}/models/detector")
target_link_libraries(edgegrasp-detect PRIVATE edgegrasp_detect_tools edgegrasp::warnings)
add_executable(edgegrasp-eval-grasps edgegrasp_eval_grasps.cpp)
target_link_libraries(edgegrasp-eval-grasps PRIVATE edgegrasp_detect_tools edgegrasp::warnings)
edgegrasp_use_tcmalloc(edgegrasp-detect)
edgegrasp_use_tcmalloc(edgegrasp-eval-grasps)
