# edge_fw/codec: the LATENT frame, owned and as a view (the latent coder's golden streams are
# checked in golden_test.cpp, which runs the whole encoder).
edgegrasp_add_test(edge_fw_latent_frame_test SOURCES latent_frame_test.cpp LIBS edgegrasp::edge_fw edgegrasp::test_support)
# Codec v2's hyper networks (HyperEncoder, ScaleIndexer) against tests/data/codec_v2, bit for bit.
edgegrasp_add_test(edge_fw_codec_v2_golden_test SOURCES codec_v2_golden_test.cpp
                   LIBS edgegrasp::edge_fw edgegrasp::test_support)
# The whole encoder against models/golden/ (image → latent → rANS stream, every Isa and thread count).
edgegrasp_add_test(edge_fw_golden_test SOURCES golden_test.cpp LIBS edgegrasp::edge_fw edgegrasp::test_support)
# Its own executable: it replaces the global operator new (encode + the send path, no allocation).
edgegrasp_add_test(edge_fw_encoder_alloc_test SOURCES encoder_alloc_test.cpp LIBS edgegrasp::edge_fw edgegrasp::test_support)
# Codec v2 on the edge: image → the whole v2 FRAME data, bit for bit; a photo round-trips.
edgegrasp_add_test(edge_fw_latent_encoder_v2_test SOURCES latent_encoder_v2_test.cpp
                   LIBS edgegrasp::edge_fw edgegrasp::test_support)
