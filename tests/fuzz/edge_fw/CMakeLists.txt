# The entropy decoder lives in entropy/ and the model loader in int8/, but tests/fuzz/ adds only the
# protocol, edge_fw and hal folders: their fuzzers sit here, beside the edge that reads both.
edgegrasp_add_fuzzer(fuzz_rans_decoder SOURCES fuzz_rans_decoder.cpp LIBS edgegrasp::entropy)

# The model loader on arbitrary bytes: must refuse (naming the field) or accept without reading
# out of bounds; an accepted model must plan and run a small frame.
edgegrasp_add_fuzzer(fuzz_model_loader SOURCES fuzz_model_loader.cpp
                     LIBS edgegrasp::int8 edgegrasp::protocol)
find_package(OpenSSL QUIET COMPONENTS Crypto)
if(OpenSSL_FOUND)
  target_link_libraries(fuzz_model_loader PRIVATE OpenSSL::Crypto)
  target_compile_definitions(fuzz_model_loader PRIVATE EDGEGRASP_FUZZ_HAVE_OPENSSL=1)
endif()

# The indexed decoder (codec v2): the input chooses the tables, the table index of every value and
# the stream.
edgegrasp_add_fuzzer(fuzz_rans_indexed_decoder SOURCES fuzz_rans_indexed_decoder.cpp
                     LIBS edgegrasp::entropy)
