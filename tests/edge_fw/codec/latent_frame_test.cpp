// The robot's wire view of a model and an encoded image: HELLO's model id and the LATENT FRAME.
#include "edgegrasp/edge_fw/codec/latent_frame.hpp"

#include <gtest/gtest.h>

#include <vector>

#include "edgegrasp/int8/model/model_loader.hpp"
#include "edgegrasp/protocol/encoder.hpp"
#include "edgegrasp/protocol/payload.hpp"
#include "edgegrasp/test_support/golden_files.hpp"

namespace efw = edgegrasp::edge_fw;
namespace ep = edgegrasp::protocol;

namespace {

edgegrasp::int8::model::ModelFile golden_model(std::vector<std::uint8_t>& bytes) {
  bytes = edgegrasp::test_support::read_file(edgegrasp::test_support::golden_dir() +
                                             "random_model.egm");
  auto loaded = edgegrasp::int8::model::load_model(bytes);
  if (!loaded) throw std::runtime_error(loaded.error().describe());
  return std::move(loaded).value();
}

}  // namespace

// Given the golden model file, the model id HELLO carries is its 8 id bytes (file offset 24,
// models/FORMAT.md §4) read little-endian, as the server reads them.
TEST(LatentFrame, WireModelIdIsTheIdBytesLittleEndian) {
  std::vector<std::uint8_t> bytes;
  const auto m = golden_model(bytes);
  std::uint64_t expected = 0;
  for (int i = 7; i >= 0; --i)
    expected = (expected << 8) | bytes.at(24 + static_cast<std::size_t>(i));
  EXPECT_EQ(efw::codec::wire_model_id(m), expected);
  EXPECT_NE(expected, 0U);
}

// Given the encoder's latent shape for a 240x320 image and that image's golden bitstream, the
// FRAME carries the shape, the image size, the model's step and the bytes, and passes every
// SPEC §5.3 field rule.
TEST(LatentFrame, CarriesShapeSizeStepAndBytesAndIsValid) {
  std::vector<std::uint8_t> bytes;
  const auto m = golden_model(bytes);
  const auto enc =
      edgegrasp::int8::model::Encoder::create(m, 240, 320, edgegrasp::int8::kernels::best_isa());
  ASSERT_TRUE(enc) << enc.error().describe();
  const auto stream = edgegrasp::test_support::read_file(edgegrasp::test_support::golden_dir() +
                                                         "qvga_240x320.rans");
  const auto f = efw::codec::latent_frame(m, enc->latent_shape(), 240, 320, stream, 42);
  EXPECT_EQ(f.scheme, ep::Scheme::kLatent);
  EXPECT_EQ(f.channels, m.latent_channels());
  EXPECT_EQ(f.height, enc->latent_shape().h);
  EXPECT_EQ(f.width, enc->latent_shape().w);
  EXPECT_EQ(f.image_height, 240);
  EXPECT_EQ(f.image_width, 320);
  EXPECT_EQ(f.scale, m.latent_step());
  EXPECT_EQ(f.zero_point, 0);
  EXPECT_EQ(f.capture_us, 42U);
  EXPECT_EQ(f.data, stream);
  const auto check = ep::validate(ep::Message{f});
  EXPECT_TRUE(check) << check.detail;
}

// Given the golden bitstream, the FRAME view borrows it (no copy) and puts the same bytes on the
// wire as the owning FRAME.
TEST(LatentFrame, ViewBorrowsTheBitstreamAndEncodesLikeTheOwningFrame) {
  std::vector<std::uint8_t> bytes;
  const auto m = golden_model(bytes);
  const auto enc =
      edgegrasp::int8::model::Encoder::create(m, 240, 320, edgegrasp::int8::kernels::best_isa());
  ASSERT_TRUE(enc) << enc.error().describe();
  const auto stream = edgegrasp::test_support::read_file(edgegrasp::test_support::golden_dir() +
                                                         "qvga_240x320.rans");
  const auto v = efw::codec::latent_frame_view(m, enc->latent_shape(), 240, 320, stream, 42);
  EXPECT_EQ(v.data.data(), stream.data());
  EXPECT_EQ(v.data.size(), stream.size());
  const auto owned = efw::codec::latent_frame(m, enc->latent_shape(), 240, 320, stream, 42);
  std::vector<std::uint8_t> wire;
  (void)ep::encode(ep::EnvelopeView{7, v}, wire);
  EXPECT_EQ(wire, ep::encode(ep::Envelope{7, owned}));
}

// Given a HELLO that already offers JPEG, announcing the golden model adds the LATENT bit (JPEG
// kept) and sets the model id, latent channels and downsample from the model file, leaves the
// device id and versions alone, and the HELLO passes SPEC §5.1's field rules.
TEST(LatentFrame, AnnounceLatent_SetsTheLatentFieldsAndKeepsTheOtherSchemes) {
  std::vector<std::uint8_t> bytes;
  const auto m = golden_model(bytes);
  ep::Hello hello;
  hello.device_id = "robot-1";
  hello.schemes = ep::scheme_bit(ep::Scheme::kJpeg);
  const ep::Hello before = hello;
  efw::codec::announce_latent(m, hello);
  EXPECT_EQ(hello.schemes, ep::scheme_bit(ep::Scheme::kJpeg) | ep::scheme_bit(ep::Scheme::kLatent));
  EXPECT_EQ(hello.model_id, efw::codec::wire_model_id(m));
  EXPECT_EQ(hello.latent_channels, m.latent_channels());
  EXPECT_GT(hello.latent_channels, 0);
  EXPECT_EQ(hello.downsample, m.downsample);
  EXPECT_GT(hello.downsample, 0);
  EXPECT_EQ(hello.device_id, before.device_id);
  EXPECT_EQ(hello.version_min, before.version_min);
  EXPECT_EQ(hello.version_max, before.version_max);
  const auto check = ep::validate(ep::Message{hello});
  EXPECT_TRUE(check) << check.detail;
}
