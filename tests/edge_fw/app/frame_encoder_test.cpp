// The edge app's FrameEncoder on the edge's one error convention (result.hpp): each scheme writes
// its FRAME or refuses with a code, where and message; the factories refuse what they cannot make.
#include "edgegrasp/edge_fw/app/frame_encoder.hpp"

#include <gtest/gtest.h>

#include <cstdint>
#include <vector>

#include "edgegrasp/edge_fw/codec/latent_frame.hpp"
#include "edgegrasp/int8/model/model_loader.hpp"
#include "edgegrasp/test_support/codec_v2_files.hpp"
#include "edgegrasp/test_support/golden_files.hpp"

namespace edgegrasp::edge_fw::app {
namespace {

TEST(FrameEncoder, Raw_WritesThePixelsOrRefusesTheWrongSize) {
  auto raw = make_raw_encoder(2, 3);
  const std::vector<std::uint8_t> rgb(2 * 3 * 3, 7);
  protocol::Frame frame;
  const auto ok = raw->encode(rgb, 42, frame);
  ASSERT_TRUE(ok) << ok.error().describe();
  EXPECT_EQ(frame.scheme, protocol::Scheme::kRaw);
  EXPECT_EQ(frame.capture_us, 42u);
  EXPECT_EQ(frame.height, 2);
  EXPECT_EQ(frame.width, 3);
  EXPECT_EQ(frame.data, rgb);

  const std::vector<std::uint8_t> short_image(5);
  const auto refused = raw->encode(short_image, 43, frame);
  ASSERT_FALSE(refused);
  EXPECT_EQ(refused.error().code, ErrorCode::kInvalidArgument);
  EXPECT_EQ(refused.error().describe(), "input: image of 5 bytes, expected 2x3x3");
}

TEST(FrameEncoder, Latent_WritesTheGoldenBitstreamOrRefusesTheWrongSize) {
  const auto bytes = test_support::read_file(test_support::golden_dir() + "random_model.egm");
  const auto model = int8::model::load_model(bytes);
  ASSERT_TRUE(model) << model.error().describe();
  auto made = make_latent_encoder(*model, "latent:test", 29, 37, 1);
  ASSERT_TRUE(made) << made.error().describe();
  auto& encoder = *made.value();
  EXPECT_EQ(encoder.scheme(), protocol::Scheme::kLatent);
  EXPECT_EQ(encoder.name(), "latent:test");

  const auto rgb = test_support::read_file(test_support::golden_dir() + "tiny_29x37.rgb");
  protocol::Frame frame;
  const auto ok = encoder.encode(rgb, 7, frame);
  ASSERT_TRUE(ok) << ok.error().describe();
  EXPECT_EQ(frame.scheme, protocol::Scheme::kLatent);
  EXPECT_EQ(frame.capture_us, 7u);
  EXPECT_EQ(frame.data, test_support::read_file(test_support::golden_dir() + "tiny_29x37.rans"));

  const std::vector<std::uint8_t> wrong(rgb.begin(), rgb.end() - 3);
  const auto refused = encoder.encode(wrong, 8, frame);
  ASSERT_FALSE(refused);
  EXPECT_EQ(refused.error().code, ErrorCode::kInvalidArgument);
  EXPECT_EQ(refused.error().describe(), "input: image of 3216 bytes, expected 29x37x3");
}

// Codec v2: each golden image of tests/data/codec_v2 gives the FRAME whose data is exactly
// <name>.frame.bin (training/codec/pipeline_v2.py), its other fields v1's: y's shape, the
// encoder's Δ, zero point 0, the captured size.
TEST(FrameEncoder, LatentV2_WritesTheGoldenFrameDataWithV1sFields) {
  const auto bundle = int8::codec::parse_codec_bundle(test_support::golden_bundle_bytes());
  ASSERT_TRUE(bundle) << bundle.error().describe();
  for (const auto& v : test_support::read_codec_v2_vectors()) {
    SCOPED_TRACE(v.name);
    auto made = make_latent_encoder_v2(*bundle, "latent-v2:test", v.height, v.width, 2);
    ASSERT_TRUE(made) << made.error().describe();
    auto& encoder = *made.value();
    EXPECT_EQ(encoder.scheme(), protocol::Scheme::kLatent);
    EXPECT_EQ(encoder.name(), "latent-v2:test");
    const auto rgb = test_support::read_file(test_support::codec_v2_dir() + v.name + ".rgb");
    protocol::Frame frame;
    const auto ok = encoder.encode(rgb, 9, frame);
    ASSERT_TRUE(ok) << ok.error().describe();
    EXPECT_EQ(frame.data,
              test_support::read_file(test_support::codec_v2_dir() + v.name + ".frame.bin"));
    EXPECT_EQ(frame.scheme, protocol::Scheme::kLatent);
    EXPECT_EQ(frame.capture_us, 9u);
    EXPECT_EQ(frame.channels, 64);
    EXPECT_EQ(frame.height, (v.height + 7) / 8);
    EXPECT_EQ(frame.width, (v.width + 7) / 8);
    EXPECT_EQ(frame.image_height, v.height);
    EXPECT_EQ(frame.image_width, v.width);
    EXPECT_EQ(frame.scale, bundle->encoder.latent_step());
    EXPECT_EQ(frame.zero_point, 0);

    const std::vector<std::uint8_t> wrong(rgb.begin(), rgb.end() - 3);
    const auto refused = encoder.encode(wrong, 10, frame);
    ASSERT_FALSE(refused);
    EXPECT_EQ(refused.error().code, ErrorCode::kInvalidArgument);
    EXPECT_EQ(refused.error().where, "input");
  }
  const auto no_threads = make_latent_encoder_v2(*bundle, "latent-v2", 64, 64, 0);
  ASSERT_FALSE(no_threads);
  EXPECT_EQ(no_threads.error().where, "arguments");
}

// HELLO for a bundle names the bundle's id (vectors.json's bundle.model_id), not its encoder's,
// with the encoder's latent channels and downsampling.
TEST(FrameEncoder, LatentV2_HelloNamesTheBundle) {
  const auto bundle = int8::codec::parse_codec_bundle(test_support::golden_bundle_bytes());
  ASSERT_TRUE(bundle) << bundle.error().describe();
  protocol::Hello hello;
  hello.schemes = protocol::scheme_bit(protocol::Scheme::kRaw);
  codec::announce_latent(*bundle, hello);
  EXPECT_EQ(hello.schemes, protocol::scheme_bit(protocol::Scheme::kRaw) |
                               protocol::scheme_bit(protocol::Scheme::kLatent));
  EXPECT_EQ(hello.model_id, codec::wire_model_id(*bundle));
  EXPECT_NE(hello.model_id, codec::wire_model_id(bundle->encoder));
  const std::string hex = test_support::golden_bundle_id_hex();
  std::uint64_t want = 0;  // the id's bytes in file order, read little-endian
  for (std::size_t i = 0; i < 8; ++i) {
    want |= std::stoull(hex.substr(2 * i, 2), nullptr, 16) << (8 * i);
  }
  EXPECT_EQ(hello.model_id, want);
  EXPECT_EQ(hello.latent_channels, 64);
  EXPECT_EQ(hello.downsample, 8);
}

TEST(FrameEncoder, Latent_RefusesAThreadCountItCannotPlan) {
  const auto bytes = test_support::read_file(test_support::golden_dir() + "random_model.egm");
  const auto model = int8::model::load_model(bytes);
  ASSERT_TRUE(model) << model.error().describe();
  const auto refused = make_latent_encoder(*model, "latent", 29, 37, 0);
  ASSERT_FALSE(refused);
  EXPECT_EQ(refused.error().code, ErrorCode::kInvalidArgument);
  EXPECT_EQ(refused.error().where, "arguments");
}

TEST(FrameEncoder, Jpeg_RefusesAQualityOutsideTheRangeOrSaysItIsNotBuilt) {
  const auto refused = make_jpeg_encoder(2, 3, 0);
  ASSERT_FALSE(refused);
  if (!have_jpeg()) {
    EXPECT_EQ(refused.error().code, ErrorCode::kUnavailable);
    EXPECT_NE(refused.error().message.find("no libturbojpeg"), std::string::npos);
    return;
  }
  EXPECT_EQ(refused.error().code, ErrorCode::kInvalidArgument);
  EXPECT_EQ(refused.error().describe(), "JPEG quality 0 is not in 1..100");

  auto made = make_jpeg_encoder(16, 16, 75);
  ASSERT_TRUE(made) << made.error().describe();
  EXPECT_EQ(made.value()->name(), "jpeg:q75");
  const std::vector<std::uint8_t> rgb(16 * 16 * 3, 128);
  protocol::Frame frame;
  const auto ok = made.value()->encode(rgb, 1, frame);
  ASSERT_TRUE(ok) << ok.error().describe();
  EXPECT_EQ(frame.scheme, protocol::Scheme::kJpeg);
  ASSERT_GE(frame.data.size(), 2u);
  EXPECT_EQ(frame.data[0], 0xFF);  // SOI
  EXPECT_EQ(frame.data[1], 0xD8);
  EXPECT_FALSE(made.value()->encode(std::vector<std::uint8_t>(3), 2, frame));
}

}  // namespace
}  // namespace edgegrasp::edge_fw::app
