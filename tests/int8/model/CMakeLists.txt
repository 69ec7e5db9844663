edgegrasp_add_test(int8_model_loader_test SOURCES model_loader_test.cpp
                   LIBS edgegrasp::int8 edgegrasp::protocol edgegrasp::test_support)
find_package(OpenSSL QUIET COMPONENTS Crypto)
if(OpenSSL_FOUND)
  target_link_libraries(int8_model_loader_test PRIVATE OpenSSL::Crypto)
  target_compile_definitions(int8_model_loader_test PRIVATE EDGEGRASP_TEST_HAVE_OPENSSL=1)
endif()
edgegrasp_add_test(int8_encoder_threads_test SOURCES encoder_threads_test.cpp
                   LIBS edgegrasp::int8 edgegrasp::test_support)
edgegrasp_add_test(int8_graph_runner_test SOURCES graph_runner_test.cpp LIBS edgegrasp::int8 edgegrasp::test_support)
edgegrasp_add_test(int8_preprocess_test SOURCES preprocess_test.cpp LIBS edgegrasp::int8)
# Conv+ADD fusion against the unfused kernels (tile remainders on every Isa, whole models).
edgegrasp_add_test(int8_fused_conv_add_test SOURCES fused_conv_add_test.cpp
                   LIBS edgegrasp::int8 edgegrasp::test_support)
edgegrasp_add_test(int8_measured_fallback_test SOURCES measured_fallback_test.cpp
                   LIBS edgegrasp::int8)
# DEPTH_TO_SPACE: the reference kernel, the loader's refusals, the runner.
edgegrasp_add_test(int8_depth_to_space_test SOURCES depth_to_space_test.cpp
                   LIBS edgegrasp::int8 edgegrasp::protocol)
if(OpenSSL_FOUND)
  target_link_libraries(int8_depth_to_space_test PRIVATE OpenSSL::Crypto)
  target_compile_definitions(int8_depth_to_space_test PRIVATE EDGEGRASP_TEST_HAVE_OPENSSL=1)
endif()
