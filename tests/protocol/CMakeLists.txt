add_library(protocol_test_support STATIC sample_messages.cpp hex.cpp)
target_include_directories(protocol_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(protocol_test_support PUBLIC edgegrasp::protocol
                      PRIVATE edgegrasp::test_support edgegrasp::warnings)
target_compile_definitions(protocol_test_support PRIVATE EDGEGRASP_TEST_DATA_DIR="${EDGEGRASP_TEST_DATA_DIR}")

edgegrasp_add_test(protocol_crc32c_test SOURCES crc32c_test.cpp LIBS edgegrasp::protocol)
edgegrasp_add_test(protocol_roundtrip_test SOURCES roundtrip_test.cpp LIBS protocol_test_support)
edgegrasp_add_test(protocol_golden_test SOURCES golden_test.cpp LIBS protocol_test_support)
edgegrasp_add_test(protocol_corruption_test SOURCES corruption_test.cpp LIBS protocol_test_support)
edgegrasp_add_test(protocol_parser_test SOURCES parser_test.cpp
                   LIBS protocol_test_support edgegrasp::test_support)
