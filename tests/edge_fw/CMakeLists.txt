edgegrasp_add_test(edge_fw_requantize_test SOURCES requantize_test.cpp
                   LIBS edgegrasp::edge_fw_kernels edgegrasp::test_support)
edgegrasp_add_test(edge_fw_reference_kernels_test SOURCES reference_conv2d_test.cpp
                   reference_add_test.cpp
                   LIBS edgegrasp::edge_fw_kernels edgegrasp::test_support)
edgegrasp_add_test(edge_fw_optimized_conv2d_test SOURCES optimized_conv2d_test.cpp
                   LIBS edgegrasp::edge_fw_kernels edgegrasp::test_support)
# The armhf toolchain targets -mfpu=neon-vfpv4, so GCC contracts a*b+c in float test code into
# VFMA, which a Cortex-A9 (VFPv3) lacks: SIGILL under QEMU_CPU=cortex-a9. The kernels are integer;
# only this test's float checks need it. (Reported to the toolchain's owner.)
if(CMAKE_SYSTEM_PROCESSOR MATCHES "^arm" AND NOT CMAKE_SYSTEM_PROCESSOR MATCHES "^arm64")
  target_compile_options(edge_fw_reference_kernels_test PRIVATE -ffp-contract=off)
endif()
edgegrasp_add_test(edge_fw_result_test SOURCES result_test.cpp LIBS edgegrasp::edge_fw_result)
edgegrasp_add_test(edge_fw_golden_test SOURCES golden_test.cpp LIBS edgegrasp::edge_fw)
edgegrasp_add_test(edge_fw_codec_v2_golden_test SOURCES codec_v2_golden_test.cpp
                   LIBS edgegrasp::edge_fw)
edgegrasp_add_test(edge_fw_model_loader_test SOURCES model_loader_test.cpp
                   LIBS edgegrasp::edge_fw edgegrasp::protocol)
find_package(OpenSSL QUIET COMPONENTS Crypto)
if(OpenSSL_FOUND)
  target_link_libraries(edge_fw_model_loader_test PRIVATE OpenSSL::Crypto)
  target_compile_definitions(edge_fw_model_loader_test PRIVATE EDGEGRASP_TEST_HAVE_OPENSSL=1)
endif()
edgegrasp_add_test(edge_fw_depth_to_space_test SOURCES depth_to_space_test.cpp
                   LIBS edgegrasp::edge_fw edgegrasp::protocol)
if(OpenSSL_FOUND)
  target_link_libraries(edge_fw_depth_to_space_test PRIVATE OpenSSL::Crypto)
  target_compile_definitions(edge_fw_depth_to_space_test PRIVATE EDGEGRASP_TEST_HAVE_OPENSSL=1)
endif()
edgegrasp_add_test(edge_fw_encoder_threads_test SOURCES encoder_threads_test.cpp
                   LIBS edgegrasp::edge_fw)
edgegrasp_add_test(edge_fw_graph_runner_test SOURCES graph_runner_test.cpp LIBS edgegrasp::edge_fw)
edgegrasp_add_test(edge_fw_encoder_alloc_test SOURCES encoder_alloc_test.cpp LIBS edgegrasp::edge_fw)
edgegrasp_add_test(edge_fw_preprocess_test SOURCES preprocess_test.cpp LIBS edgegrasp::edge_fw)
edgegrasp_add_test(edge_fw_ppm_file_test SOURCES ppm_file_test.cpp LIBS edgegrasp::edge_fw_io)
edgegrasp_add_test(edge_fw_latent_frame_test SOURCES latent_frame_test.cpp LIBS edgegrasp::edge_fw)

# The encode tool end to end on a golden vector (runs under the emulator in cross builds; the
# emulator's argument list travels '|'-separated, since add_test would split a ';' list).
string(REPLACE ";" "|" edgegrasp_emulator "${CMAKE_CROSSCOMPILING_EMULATOR}")
add_test(NAME EncodeTool.GoldenRawImage_WritesTheGoldenBitstream
         COMMAND ${CMAKE_COMMAND}
                 -DTOOL=$<TARGET_FILE:edgegrasp-encode>
                 -DEMULATOR=${edgegrasp_emulator}
                 -DGOLDEN=${PROJECT_SOURCE_DIR}/models/golden
                 -DOUT=${CMAKE_CURRENT_BINARY_DIR}/encode_tool_out.rans
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/encode_tool_test.cmake)
set_tests_properties(EncodeTool.GoldenRawImage_WritesTheGoldenBitstream PROPERTIES TIMEOUT 300)
edgegrasp_add_test(edge_fw_optimized_add_test SOURCES optimized_add_test.cpp
                   LIBS edgegrasp::edge_fw_kernels edgegrasp::test_support)
add_subdirectory(offload)
add_subdirectory(calib)
add_subdirectory(app)
