# Codec v2's shared half: the bundle (.egc: the golden parts assembled, every refusal of FORMAT.md
# section 5) and the v2 latent stream (the header's split, LatentDecoderV2 on the golden streams:
# what the server decodes with, tested here on every target).
edgegrasp_add_test(int8_codec_bundle_test SOURCES codec_bundle_test.cpp
                   LIBS edgegrasp::int8 edgegrasp::test_support)
edgegrasp_add_test(int8_latent_stream_v2_test SOURCES latent_stream_v2_test.cpp
                   LIBS edgegrasp::int8 edgegrasp::test_support)
