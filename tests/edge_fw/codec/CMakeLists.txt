# edge_fw/codec: the LATENT frame, owned and as a view (the latent coder's golden streams are
# checked in model/golden_test.cpp, which runs the whole encoder).
edgegrasp_add_test(edge_fw_latent_frame_test SOURCES latent_frame_test.cpp LIBS edgegrasp::edge_fw)
