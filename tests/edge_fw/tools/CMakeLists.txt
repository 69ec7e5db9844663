# edge_fw/tools: the encode tool end to end on a golden vector (runs under the emulator in cross
# builds; the emulator's argument list travels '|'-separated, since add_test would split a ';'
# list).
string(REPLACE ";" "|" edgegrasp_emulator "${CMAKE_CROSSCOMPILING_EMULATOR}")
add_test(NAME EncodeTool.GoldenRawImage_WritesTheGoldenBitstream
         COMMAND ${CMAKE_COMMAND}
                 -DTOOL=$<TARGET_FILE:edgegrasp-encode>
                 -DEMULATOR=${edgegrasp_emulator}
                 -DGOLDEN=${PROJECT_SOURCE_DIR}/models/golden
                 -DOUT=${CMAKE_CURRENT_BINARY_DIR}/encode_tool_out.rans
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/encode_tool_test.cmake)
set_tests_properties(EncodeTool.GoldenRawImage_WritesTheGoldenBitstream PROPERTIES TIMEOUT 300)
# Codec v2: the tool with tests/data/codec_v2/bundle.egc writes exactly <name>.frame.bin.
add_test(NAME EncodeTool.CodecV2Bundle_WritesTheGoldenFrameData
         COMMAND ${CMAKE_COMMAND}
                 -DTOOL=$<TARGET_FILE:edgegrasp-encode>
                 -DEMULATOR=${edgegrasp_emulator}
                 -DDATA=${PROJECT_SOURCE_DIR}/tests/data/codec_v2
                 -DGOLDEN=${PROJECT_SOURCE_DIR}/models/golden
                 -DOUT=${CMAKE_CURRENT_BINARY_DIR}/encode_tool_v2_out.bin
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/encode_tool_v2_test.cmake)
set_tests_properties(EncodeTool.CodecV2Bundle_WritesTheGoldenFrameData PROPERTIES TIMEOUT 300)
