# Tiny TorchScript/ONNX graphs made by PyTorch at build time (Debian's /usr/bin/python3).
set(TINY_MODELS_DIR "${CMAKE_CURRENT_BINARY_DIR}/tiny_models")
set(TINY_MODEL_FILES tiny_decoder.pt tiny_decoder.onnx tiny_backbone.pt tiny_backbone.onnx
    decoder_in.bin decoder_out.bin backbone_in.bin backbone_out0.bin backbone_out1.bin)
list(TRANSFORM TINY_MODEL_FILES PREPEND "${TINY_MODELS_DIR}/")
add_custom_command(OUTPUT ${TINY_MODEL_FILES}
  COMMAND /usr/bin/python3 "${CMAKE_CURRENT_SOURCE_DIR}/make_tiny_models.py" "${TINY_MODELS_DIR}"
  DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/make_tiny_models.py"
  COMMENT "Exporting tiny test graphs with PyTorch")
add_custom_target(server_tiny_models DEPENDS ${TINY_MODEL_FILES})

edgegrasp_add_test(server_backend_test SOURCES backend_test.cpp LIBS edgegrasp::server_infer)
edgegrasp_add_test(server_codec_input_test SOURCES codec_input_test.cpp
  LIBS edgegrasp::server_infer opencv_core opencv_imgcodecs)
target_include_directories(server_codec_input_test SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
edgegrasp_add_test(server_pipeline_test SOURCES pipeline_test.cpp LIBS edgegrasp::server_infer)
# Codec v2 on the server: the bundle and the integer hyper path on tests/data/codec_v2.
edgegrasp_add_test(server_codec_v2_test SOURCES codec_v2_test.cpp
  LIBS edgegrasp::server_infer edgegrasp::test_support)
foreach(t server_backend_test server_pipeline_test)
  add_dependencies(${t} server_tiny_models)
  target_compile_definitions(${t} PRIVATE EDGEGRASP_TINY_MODELS="${TINY_MODELS_DIR}"
    EDGEGRASP_HAS_TORCH=$<BOOL:${EDGEGRASP_SERVER_TORCH}>)
endforeach()
