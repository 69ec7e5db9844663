// Codec v2 on the edge (codec::LatentEncoderV2): each golden image of tests/data/codec_v2 encodes
// with bundle.egc to exactly <name>.frame.bin (the whole FRAME data training/codec/pipeline_v2.py
// writes) on every Isa and on one and two threads; a real photo (models/golden/qvga_240x320, the
// robot's 320×240) round-trips through LatentDecoderV2 to the encoder's own latent.
#include "edgegrasp/edge_fw/codec/latent_encoder_v2.hpp"

#include <gtest/gtest.h>

#include <cstring>
#include <string>
#include <vector>

#include "edgegrasp/int8/codec/latent_stream_v2.hpp"
#include "edgegrasp/test_support/codec_v2_files.hpp"

namespace edgegrasp::edge_fw::codec {
namespace {

using Bytes = std::vector<std::uint8_t>;

int8::codec::CodecBundle golden_bundle() {
  auto b = int8::codec::parse_codec_bundle(test_support::golden_bundle_bytes());
  if (!b) throw std::runtime_error("bundle.egc refused: " + b.error().describe());
  return std::move(b).value();
}

template <class T>
bool same(std::span<const T> got, const Bytes& want) {
  return got.size() == want.size() && std::memcmp(got.data(), want.data(), want.size()) == 0;
}

TEST(LatentEncoderV2, GoldenImages_GiveTheGoldenFrameDataOnEveryIsaAndThreadCount) {
  const int8::codec::CodecBundle bundle = golden_bundle();
  const auto vectors = test_support::read_codec_v2_vectors();
  ASSERT_EQ(vectors.size(), 3u);
  for (const auto& v : vectors) {
    const std::string base = test_support::codec_v2_dir() + v.name;
    const Bytes rgb = test_support::read_file(base + ".rgb");
    const Bytes want = test_support::read_file(base + ".frame.bin");
    const Bytes want_y = test_support::read_file(base + ".y.i8");
    const Bytes want_z_stream = test_support::read_file(base + ".z.rans");
    for (const int8::kernels::Isa isa : int8::kernels::supported_isas()) {
      for (const std::uint32_t threads : {1u, 2u}) {
        SCOPED_TRACE(v.name + ", " + std::string(int8::kernels::isa_name(isa)) + ", " +
                     std::to_string(threads) + " thread(s)");
        auto enc = LatentEncoderV2::create(bundle, v.height, v.width, isa,
                                           {.threads = threads, .min_split_work = 0});
        ASSERT_TRUE(enc) << enc.error().describe();
        for (int round = 0; round < 2; ++round) {  // the same bytes frame after frame
          const auto data = enc->encode(rgb);
          ASSERT_TRUE(data) << data.error().describe();
          EXPECT_TRUE(same(*data, want));
          EXPECT_TRUE(same(enc->latent(), want_y));
          EXPECT_EQ(enc->z_bytes(), want_z_stream.size());
        }
      }
    }
  }
}

TEST(LatentEncoderV2, RealPhoto_RoundTripsThroughTheDecoder) {
  const int8::codec::CodecBundle bundle = golden_bundle();
  const Bytes rgb = test_support::read_file(test_support::golden_dir() + "qvga_240x320.rgb");
  auto enc = LatentEncoderV2::create(bundle, 240, 320);
  ASSERT_TRUE(enc) << enc.error().describe();
  EXPECT_EQ(enc->latent_shape().h, 30);
  EXPECT_EQ(enc->latent_shape().w, 40);
  EXPECT_EQ(enc->latent_shape().c, 64);
  EXPECT_EQ(enc->z_shape().h, 8);
  EXPECT_EQ(enc->z_shape().w, 10);
  const auto data = enc->encode(rgb);
  ASSERT_TRUE(data) << data.error().describe();
  const Bytes sent(data->begin(), data->end());
  // The v1 stream of this image with the same encoder (models/golden/qvga_240x320.rans): the
  // hyperprior's must be a different stream; its length is printed for the record.
  std::printf("qvga_240x320: v2 data %zu bytes (z %zu), v1 stream %zu bytes\n", sent.size(),
              enc->z_bytes(),
              test_support::read_file(test_support::golden_dir() + "qvga_240x320.rans").size());
  EXPECT_EQ(sent[0], int8::codec::kLatentStreamVersion2);

  auto dec = int8::codec::LatentDecoderV2::create(bundle, 30, 40);
  ASSERT_TRUE(dec) << dec.error().describe();
  const auto y = dec->decode(sent);
  ASSERT_TRUE(y) << y.error().describe();
  ASSERT_EQ(y->size(), enc->latent().size());
  EXPECT_EQ(std::memcmp(y->data(), enc->latent().data(), y->size()), 0);
  EXPECT_TRUE(same(std::span<const std::int8_t>(*y),
                   test_support::read_file(test_support::golden_dir() + "qvga_240x320.latent.i8")));
}

TEST(LatentEncoderV2, RefusesAnImageOfTheWrongSizeOrASizeItCannotPlan) {
  const int8::codec::CodecBundle bundle = golden_bundle();
  auto enc = LatentEncoderV2::create(bundle, 64, 64);
  ASSERT_TRUE(enc) << enc.error().describe();
  const auto refused = enc->encode(Bytes(64 * 64 * 3 - 1));
  ASSERT_FALSE(refused);
  EXPECT_EQ(refused.error().describe(), "input: image of 12287 bytes, expected 64x64x3");
  const auto no_plan = LatentEncoderV2::create(bundle, 0, 64);
  ASSERT_FALSE(no_plan);
  EXPECT_EQ(no_plan.error().code, ErrorCode::kInvalidArgument);
  const auto no_threads =
      LatentEncoderV2::create(bundle, 64, 64, int8::kernels::best_isa(), {.threads = 0});
  ASSERT_FALSE(no_threads);
  EXPECT_EQ(no_threads.error().where, "arguments");
}

}  // namespace
}  // namespace edgegrasp::edge_fw::codec
