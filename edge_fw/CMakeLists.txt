# edge_fw: the fixed-point int8 encoder firmware, on the int8 runtime (int8/: kernels, model
# loader, graph runner, codec v2's hyper path).
#   edgegrasp::edge_fw_result   result.hpp: the edge's error convention (the runtime's)
#   edgegrasp::edge_fw          the latent codec (LATENT stream and frame)
#   edgegrasp::edge_fw_io       image files (PPM) for the encode tool and the tests
# No OpenCV, no framework: the standard library, edgegrasp::int8, edgegrasp::entropy and
# edgegrasp::protocol only.

# The edge's one error convention, the runtime's Result<T> (result.hpp; header only).
add_library(edgegrasp_edge_fw_result INTERFACE)
add_library(edgegrasp::edge_fw_result ALIAS edgegrasp_edge_fw_result)
target_include_directories(edgegrasp_edge_fw_result INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(edgegrasp_edge_fw_result INTERFACE edgegrasp::int8_result)

# The edge's latent codec over the int8 runtime: the v1 LATENT stream and frame, codec v2's
# encoder (y → h_a → ẑ → h_s → k → the v2 FRAME data).
add_library(edgegrasp_edge_fw
  codec/latent_coder.cpp
  codec/latent_frame.cpp
  codec/latent_encoder_v2.cpp)
add_library(edgegrasp::edge_fw ALIAS edgegrasp_edge_fw)
target_include_directories(edgegrasp_edge_fw PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(edgegrasp_edge_fw
  PUBLIC edgegrasp::edge_fw_result edgegrasp::int8 edgegrasp::entropy edgegrasp::protocol
  PRIVATE edgegrasp::warnings)

add_subdirectory(io)
add_executable(edgegrasp-encode tools/encode_main.cpp)
target_link_libraries(edgegrasp-encode
  PRIVATE edgegrasp::edge_fw edgegrasp::edge_fw_io edgegrasp::warnings)

# The robot: offloading-scheme selection, the camera/table calibration and the application.
add_subdirectory(offload)
add_subdirectory(calib)
add_subdirectory(app)
