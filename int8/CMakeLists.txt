# int8: the integer network runtime both halves run (models/FORMAT.md sections 1, 4, 5).
#   edgegrasp::int8_result   result.hpp: the runtime's error convention, also the edge's (header only)
#   edgegrasp::int8_kernels  reference kernels + this target's optimized family
#   edgegrasp::int8          model loader, graph runner, codec v2's hyper path (bundle, h_a, h_s,
#                            the v2 latent stream's decoder)
# The edge encodes with it; the server runs codec v2's hyper-decoder with it, so the scale
# indices are the same bits on both sides. No OpenCV, no framework, no I/O: the standard library
# (and edgegrasp::entropy, edgegrasp::protocol for CRC32C) only.

add_library(edgegrasp_int8_result INTERFACE)
add_library(edgegrasp::int8_result ALIAS edgegrasp_int8_result)
target_include_directories(edgegrasp_int8_result INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_compile_features(edgegrasp_int8_result INTERFACE cxx_std_20)

add_library(edgegrasp_int8_kernels
  kernels/params_validation.cpp
  kernels/conv2d_common.cpp
  kernels/reference/conv2d.cpp
  kernels/reference/add.cpp
  kernels/reference/depth_to_space.cpp)
add_library(edgegrasp::int8_kernels ALIAS edgegrasp_int8_kernels)
target_include_directories(edgegrasp_int8_kernels PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_compile_features(edgegrasp_int8_kernels PUBLIC cxx_std_20)
target_link_libraries(edgegrasp_int8_kernels PRIVATE edgegrasp::warnings)

# The optimized family follows the target architecture (kernel_config.hpp checks the same from
# the compiler's macros). Only the microkernel TUs get ISA flags; everything else stays baseline
# so one binary runs on every CPU of the family and dispatches at run time.
if(CMAKE_SYSTEM_PROCESSOR MATCHES "^(x86_64|AMD64|amd64)$")
  target_sources(edgegrasp_int8_kernels PRIVATE
    kernels/x86/conv2d.cpp kernels/x86/conv2d_avx2.cpp kernels/x86/conv2d_avx512vnni.cpp
    kernels/x86/add.cpp kernels/x86/add_avx2.cpp kernels/x86/add_avx512.cpp)
  set_source_files_properties(kernels/x86/conv2d_avx2.cpp kernels/x86/add_avx2.cpp
    PROPERTIES COMPILE_OPTIONS "-mavx2")
  set_source_files_properties(kernels/x86/add_avx512.cpp PROPERTIES
    COMPILE_OPTIONS "-mavx512f;-mavx512bw;-mavx512vl")
  set_source_files_properties(kernels/x86/conv2d_avx512vnni.cpp PROPERTIES
    COMPILE_OPTIONS "-mavx512f;-mavx512bw;-mavx512vl;-mavx512vnni")
elseif(CMAKE_SYSTEM_PROCESSOR MATCHES "^(aarch64|arm64)$")
  target_sources(edgegrasp_int8_kernels PRIVATE
    kernels/neon/conv2d.cpp kernels/neon/conv2d_neon.cpp kernels/neon/conv2d_dotprod.cpp
    kernels/neon/conv2d_mull.cpp kernels/neon/add.cpp)
  set_source_files_properties(kernels/neon/conv2d_dotprod.cpp PROPERTIES
    COMPILE_OPTIONS "-march=armv8.2-a+dotprod")
elseif(CMAKE_SYSTEM_PROCESSOR MATCHES "^arm")
  target_sources(edgegrasp_int8_kernels PRIVATE
    kernels/neon/conv2d.cpp kernels/neon/conv2d_neon.cpp kernels/neon/conv2d_mull.cpp
    kernels/neon/add.cpp)
else()
  message(FATAL_ERROR "int8: no optimized kernel family for ${CMAKE_SYSTEM_PROCESSOR}")
endif()

# The model runtime (loader, planner, graph runner, worker pool) and codec v2's integer hyper path.
# OpenSSL (host only here) verifies the model id.
add_library(edgegrasp_int8
  model/model_loader.cpp
  model/preprocess.cpp
  model/graph_runner.cpp
  model/worker_pool.cpp
  model/measured_fallback.cpp
  codec/hyperprior.cpp
  codec/codec_bundle.cpp
  codec/latent_stream_v2.cpp)
add_library(edgegrasp::int8 ALIAS edgegrasp_int8)
target_include_directories(edgegrasp_int8 PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
find_package(Threads REQUIRED)  # the encoder's worker pool
target_link_libraries(edgegrasp_int8
  PUBLIC edgegrasp::int8_result edgegrasp::int8_kernels edgegrasp::entropy
         edgegrasp::protocol
  PRIVATE edgegrasp::warnings Threads::Threads)
find_package(OpenSSL QUIET COMPONENTS Crypto)
if(OpenSSL_FOUND)
  target_link_libraries(edgegrasp_int8 PRIVATE OpenSSL::Crypto)
  target_compile_definitions(edgegrasp_int8 PRIVATE EDGEGRASP_INT8_HAVE_OPENSSL=1)
else()
  target_compile_definitions(edgegrasp_int8 PRIVATE EDGEGRASP_INT8_HAVE_OPENSSL=0)
  message(STATUS "int8: no OpenSSL for this target; the loader checks CRC32C but not model_id")
endif()

