# Inference: backends (LibTorch in exactly one translation unit: its headers cost tens of
# seconds per file), model-file tables, frame inputs and the batching pipeline.
add_library(edgegrasp_server_infer
  src/backend.cpp
  src/opencv_backend.cpp
  src/codec_model.cpp
  src/frame_input.cpp
  src/image_batch.cpp
  src/latent_decoder.cpp
  src/latent_decoder_v2.cpp
  src/pipeline.cpp)
add_library(edgegrasp::server_infer ALIAS edgegrasp_server_infer)
target_include_directories(edgegrasp_server_infer PUBLIC include)
target_link_libraries(edgegrasp_server_infer
  PUBLIC edgegrasp::protocol edgegrasp::entropy edgegrasp::server_net edgegrasp::server_batch
         edgegrasp::server_metrics
  PRIVATE edgegrasp::detect_opencv opencv_core opencv_imgproc opencv_imgcodecs opencv_dnn spdlog::spdlog fmt::fmt
          edgegrasp::warnings)
# Codec v2: its hyper-decoder must give the edge's bits exactly, so the server runs the integer
# runtime the edge encodes with (int8/: codec bundle, v2 stream decoder, kernels, graph runner);
# only src/latent_decoder_v2.cpp includes it.
target_link_libraries(edgegrasp_server_infer PRIVATE edgegrasp::int8)
# libturbojpeg reads a JPEG's declared size before OpenCV decodes it (decompression bombs).
find_package(PkgConfig REQUIRED)
pkg_check_modules(SERVER_TURBOJPEG REQUIRED IMPORTED_TARGET libturbojpeg)
target_link_libraries(edgegrasp_server_infer PRIVATE PkgConfig::SERVER_TURBOJPEG)
if(EDGEGRASP_SERVER_TORCH)
  target_sources(edgegrasp_server_infer PRIVATE src/torch_backend.cpp)
  # LibTorch's headers are third-party: include them as system headers so our warning flags
  # (-Wshadow, -Wconversion, ...) apply to our code only.
  target_include_directories(edgegrasp_server_infer SYSTEM PRIVATE ${TORCH_INCLUDE_DIRS})
  target_link_libraries(edgegrasp_server_infer PRIVATE ${TORCH_LIBRARIES})
  if(EDGEGRASP_SERVER_CUDA)
    target_compile_definitions(edgegrasp_server_infer PRIVATE EDGEGRASP_TORCH_CUDA=1)
  endif()
else()
  target_sources(edgegrasp_server_infer PRIVATE src/torch_unavailable.cpp)
endif()
if(TARGET edgegrasp::detect)
  target_sources(edgegrasp_server_infer PRIVATE src/two_stage_detector.cpp)
  target_link_libraries(edgegrasp_server_infer PUBLIC edgegrasp::detect)
  target_compile_definitions(edgegrasp_server_infer PUBLIC EDGEGRASP_HAS_DETECT=1)
endif()
