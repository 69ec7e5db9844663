# edge_fw/model: the .egm loader, preprocessing, the graph runner (golden vectors, threads,
# allocations per frame; the allocation test also covers the send path through codec/).
edgegrasp_add_test(edge_fw_golden_test SOURCES golden_test.cpp LIBS edgegrasp::edge_fw)
edgegrasp_add_test(edge_fw_model_loader_test SOURCES model_loader_test.cpp
                   LIBS edgegrasp::edge_fw edgegrasp::protocol)
find_package(OpenSSL QUIET COMPONENTS Crypto)
if(OpenSSL_FOUND)
  target_link_libraries(edge_fw_model_loader_test PRIVATE OpenSSL::Crypto)
  target_compile_definitions(edge_fw_model_loader_test PRIVATE EDGEGRASP_TEST_HAVE_OPENSSL=1)
endif()
edgegrasp_add_test(edge_fw_encoder_threads_test SOURCES encoder_threads_test.cpp
                   LIBS edgegrasp::edge_fw)
edgegrasp_add_test(edge_fw_graph_runner_test SOURCES graph_runner_test.cpp LIBS edgegrasp::edge_fw)
# Its own executable: it replaces the global operator new.
edgegrasp_add_test(edge_fw_encoder_alloc_test SOURCES encoder_alloc_test.cpp LIBS edgegrasp::edge_fw)
edgegrasp_add_test(edge_fw_preprocess_test SOURCES preprocess_test.cpp LIBS edgegrasp::edge_fw)
# Conv+ADD fusion against the unfused kernels (tile remainders on every Isa, whole models).
edgegrasp_add_test(edge_fw_fused_conv_add_test SOURCES fused_conv_add_test.cpp
                   LIBS edgegrasp::edge_fw edgegrasp::test_support)
edgegrasp_add_test(edge_fw_measured_fallback_test SOURCES measured_fallback_test.cpp
                   LIBS edgegrasp::edge_fw)
# DEPTH_TO_SPACE: the reference kernel, the loader's refusals, the runner.
edgegrasp_add_test(edge_fw_depth_to_space_test SOURCES depth_to_space_test.cpp
                   LIBS edgegrasp::edge_fw edgegrasp::protocol)
if(OpenSSL_FOUND)
  target_link_libraries(edge_fw_depth_to_space_test PRIVATE OpenSSL::Crypto)
  target_compile_definitions(edge_fw_depth_to_space_test PRIVATE EDGEGRASP_TEST_HAVE_OPENSSL=1)
endif()
