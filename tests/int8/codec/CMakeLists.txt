# Codec v2's hyper networks (HyperEncoder, ScaleIndexer) against tests/data/codec_v2, bit for bit.
edgegrasp_add_test(int8_codec_v2_golden_test SOURCES codec_v2_golden_test.cpp
                   LIBS edgegrasp::int8 edgegrasp::test_support)
