# The entropy decoder lives in entropy/, but tests/fuzz/ adds only the protocol, edge_fw and hal
# folders; its fuzzer sits here beside the model loader's.
edgegrasp_add_fuzzer(fuzz_rans_decoder SOURCES fuzz_rans_decoder.cpp LIBS edgegrasp::entropy)
