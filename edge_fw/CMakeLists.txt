# edge_fw: the fixed-point int8 encoder firmware.
#   edgegrasp::edge_fw_result   result.hpp: the edge's one error convention (header only)
#   edgegrasp::edge_fw_kernels  reference kernels + this target's optimized family
#   edgegrasp::edge_fw          model loader, graph runner, latent codec
#   edgegrasp::edge_fw_io       image files (PPM) for the encode tool and the tests
# No OpenCV, no framework: the standard library (and edgegrasp::entropy) only.

add_library(edgegrasp_edge_fw_result INTERFACE)
add_library(edgegrasp::edge_fw_result ALIAS edgegrasp_edge_fw_result)
target_include_directories(edgegrasp_edge_fw_result INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_compile_features(edgegrasp_edge_fw_result INTERFACE cxx_std_20)

add_library(edgegrasp_edge_fw_kernels
  kernels/params_validation.cpp
  kernels/conv2d_common.cpp
  kernels/reference/conv2d.cpp
  kernels/reference/add.cpp
  kernels/reference/depth_to_space.cpp)
add_library(edgegrasp::edge_fw_kernels ALIAS edgegrasp_edge_fw_kernels)
target_include_directories(edgegrasp_edge_fw_kernels PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_compile_features(edgegrasp_edge_fw_kernels PUBLIC cxx_std_20)
target_link_libraries(edgegrasp_edge_fw_kernels PRIVATE edgegrasp::warnings)

# The optimized family follows the target architecture (kernel_config.hpp checks the same from
# the compiler's macros). Only the microkernel TUs get ISA flags; everything else stays baseline
# so one binary runs on every CPU of the family and dispatches at run time.
if(CMAKE_SYSTEM_PROCESSOR MATCHES "^(x86_64|AMD64|amd64)$")
  target_sources(edgegrasp_edge_fw_kernels PRIVATE
    kernels/x86/conv2d.cpp kernels/x86/conv2d_avx2.cpp kernels/x86/conv2d_avx512vnni.cpp
    kernels/x86/add.cpp kernels/x86/add_avx2.cpp kernels/x86/add_avx512.cpp)
  set_source_files_properties(kernels/x86/conv2d_avx2.cpp kernels/x86/add_avx2.cpp
    PROPERTIES COMPILE_OPTIONS "-mavx2")
  set_source_files_properties(kernels/x86/add_avx512.cpp PROPERTIES
    COMPILE_OPTIONS "-mavx512f;-mavx512bw;-mavx512vl")
  set_source_files_properties(kernels/x86/conv2d_avx512vnni.cpp PROPERTIES
    COMPILE_OPTIONS "-mavx512f;-mavx512bw;-mavx512vl;-mavx512vnni")
elseif(CMAKE_SYSTEM_PROCESSOR MATCHES "^(aarch64|arm64)$")
  target_sources(edgegrasp_edge_fw_kernels PRIVATE
    kernels/neon/conv2d.cpp kernels/neon/conv2d_neon.cpp kernels/neon/conv2d_dotprod.cpp
    kernels/neon/conv2d_mull.cpp kernels/neon/add.cpp)
  set_source_files_properties(kernels/neon/conv2d_dotprod.cpp PROPERTIES
    COMPILE_OPTIONS "-march=armv8.2-a+dotprod")
elseif(CMAKE_SYSTEM_PROCESSOR MATCHES "^arm")
  target_sources(edgegrasp_edge_fw_kernels PRIVATE
    kernels/neon/conv2d.cpp kernels/neon/conv2d_neon.cpp kernels/neon/conv2d_mull.cpp
    kernels/neon/add.cpp)
else()
  message(FATAL_ERROR "edge_fw: no optimized kernel family for ${CMAKE_SYSTEM_PROCESSOR}")
endif()

# The model runtime and the latent codec. OpenSSL (host only here) verifies the model id.
add_library(edgegrasp_edge_fw
  model/model_loader.cpp
  model/preprocess.cpp
  model/graph_runner.cpp
  model/worker_pool.cpp
  model/measured_fallback.cpp
  codec/latent_coder.cpp
  codec/latent_frame.cpp
  codec/hyperprior.cpp
  codec/codec_bundle.cpp
  codec/latent_stream_v2.cpp
  codec/latent_encoder_v2.cpp)
add_library(edgegrasp::edge_fw ALIAS edgegrasp_edge_fw)
target_include_directories(edgegrasp_edge_fw PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
find_package(Threads REQUIRED)  # the encoder's worker pool
target_link_libraries(edgegrasp_edge_fw
  PUBLIC edgegrasp::edge_fw_result edgegrasp::edge_fw_kernels edgegrasp::entropy
         edgegrasp::protocol
  PRIVATE edgegrasp::warnings Threads::Threads)
find_package(OpenSSL QUIET COMPONENTS Crypto)
if(OpenSSL_FOUND)
  target_link_libraries(edgegrasp_edge_fw PRIVATE OpenSSL::Crypto)
  target_compile_definitions(edgegrasp_edge_fw PRIVATE EDGEGRASP_EDGE_FW_HAVE_OPENSSL=1)
else()
  target_compile_definitions(edgegrasp_edge_fw PRIVATE EDGEGRASP_EDGE_FW_HAVE_OPENSSL=0)
  message(STATUS "edge_fw: no OpenSSL for this target; the loader checks CRC32C but not model_id")
endif()

add_subdirectory(io)
add_executable(edgegrasp-encode tools/encode_main.cpp)
target_link_libraries(edgegrasp-encode
  PRIVATE edgegrasp::edge_fw edgegrasp::edge_fw_io edgegrasp::warnings)

# The robot: offloading-scheme selection, the camera/table calibration and the application.
add_subdirectory(offload)
add_subdirectory(calib)
add_subdirectory(app)
