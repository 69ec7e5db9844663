# edge_fw/codec: the LATENT frame, owned and as a view (the latent coder's golden streams are
# checked in model/golden_test.cpp, which runs the whole encoder).
edgegrasp_add_test(edge_fw_latent_frame_test SOURCES latent_frame_test.cpp LIBS edgegrasp::edge_fw)
# Codec v2's hyper networks (HyperEncoder, ScaleIndexer) against tests/data/codec_v2, bit for bit.
edgegrasp_add_test(edge_fw_codec_v2_golden_test SOURCES codec_v2_golden_test.cpp
                   LIBS edgegrasp::edge_fw)
