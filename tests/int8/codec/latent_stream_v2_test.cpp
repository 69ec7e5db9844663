// Codec v2's latent bitstream (models/FORMAT.md section 5): the header's split and its refusals,
// and LatentDecoderV2 on the golden vectors of tests/data/codec_v2 (bundle.egc; each
// <name>.frame.bin, the header then ẑ's and y's golden streams, decodes to <name>.y.i8) on every
// Isa, with each corruption of the streams refused.
#include "edgegrasp/int8/codec/latent_stream_v2.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <string>
#include <vector>

#include "edgegrasp/test_support/codec_v2_files.hpp"

namespace edgegrasp::int8::codec {
namespace {

using Bytes = std::vector<std::uint8_t>;

Bytes stream_v2(const Bytes& z, const Bytes& y) {
  // Sized once, then filled (GCC 12 -O3 warns, wrongly, on growing a vector from the header).
  const auto h = latent_stream_v2_header(static_cast<std::uint32_t>(z.size()));
  Bytes d(h.size() + z.size() + y.size());
  const auto at = std::copy(h.begin(), h.end(), d.begin());
  std::copy(y.begin(), y.end(), std::copy(z.begin(), z.end(), at));
  return d;
}

void expect_refused(std::span<const std::uint8_t> data, const std::string& message_part) {
  const auto r = split_latent_stream_v2(data);
  ASSERT_FALSE(r) << "accepted; expected a refusal naming " << message_part;
  EXPECT_EQ(r.error().code, ErrorCode::kBadField);
  EXPECT_EQ(r.error().where, "latent stream");
  EXPECT_NE(r.error().message.find(message_part), std::string::npos) << r.error().describe();
}

TEST(LatentStreamV2, Header_LayoutAndSplit) {
  const auto h = latent_stream_v2_header(0x01020304u);
  EXPECT_EQ(Bytes(h.begin(), h.end()), (Bytes{2, 0, 0, 0, 4, 3, 2, 1}));
  const Bytes z = {1, 2, 3, 4, 5, 6}, y = {7, 8, 9, 10};
  const Bytes d = stream_v2(z, y);
  const auto s = split_latent_stream_v2(d);
  ASSERT_TRUE(s) << s.error().describe();
  EXPECT_EQ(Bytes(s->z.begin(), s->z.end()), z);
  EXPECT_EQ(Bytes(s->y.begin(), s->y.end()), y);
  EXPECT_EQ(s->z.data(), d.data() + 8);  // views, not copies
}

TEST(LatentStreamV2, Header_RefusesEachBrokenField) {
  const Bytes good = stream_v2({1, 2, 3, 4}, {5, 6, 7, 8});
  expect_refused(std::span(good).first(15), "shorter than 16");
  Bytes b = good;
  b[0] = 1;
  expect_refused(b, "stream_version 1");
  for (std::size_t i = 1; i < 4; ++i) {
    b = good;
    b[i] = 0x80;
    expect_refused(b, "reserved");
  }
  b = good;
  b[4] = 3;  // odd
  expect_refused(b, "z_bytes 3");
  b = good;
  b[4] = 2;  // shorter than a stream's final state
  expect_refused(b, "z_bytes 2");
  b = good;
  b[4] = 6;  // leaves 2 bytes for y
  expect_refused(b, "z_bytes 6 not even in [4, 4]");
  b = good;
  b[7] = 0x80;  // 2^31 + 4
  expect_refused(b, "z_bytes 2147483652");
  b = good;
  b.push_back(0);  // y of 5 bytes
  expect_refused(b, "y stream of 5 bytes (odd)");
}

class LatentDecoderV2Golden : public ::testing::Test {
 protected:
  CodecBundle bundle = [] {
    auto b = parse_codec_bundle(test_support::golden_bundle_bytes());
    if (!b) throw std::runtime_error("golden bundle refused: " + b.error().describe());
    return std::move(b).value();
  }();
  std::vector<test_support::CodecV2Vector> vectors = test_support::read_codec_v2_vectors();

  static Bytes file(const std::string& name) {
    return test_support::read_file(test_support::codec_v2_dir() + name);
  }
  // The encoder's latent size for a vector (f = 8, the images padded up).
  model::TensorShape latent(const test_support::CodecV2Vector& v) const {
    const auto f = static_cast<std::int32_t>(bundle.encoder.downsample);
    return {(v.height + f - 1) / f, (v.width + f - 1) / f,
            static_cast<std::int32_t>(bundle.encoder.latent_channels())};
  }
};

TEST_F(LatentDecoderV2Golden, GoldenFrames_DecodeToTheGoldenLatentOnEveryIsa) {
  ASSERT_EQ(vectors.size(), 3u);
  for (const auto& v : vectors) {
    const Bytes data = file(v.name + ".frame.bin");  // the whole FRAME data
    EXPECT_EQ(data, stream_v2(file(v.name + ".z.rans"), file(v.name + ".y.rans")));
    const Bytes want_y = file(v.name + ".y.i8"), want_z = file(v.name + ".z.i8");
    const model::TensorShape ls = latent(v);
    for (const kernels::Isa isa : kernels::supported_isas()) {
      SCOPED_TRACE(v.name + ", " + std::string(kernels::isa_name(isa)));
      auto dec = LatentDecoderV2::create(bundle, ls.h, ls.w, isa);
      ASSERT_TRUE(dec) << dec.error().describe();
      EXPECT_EQ(dec->latent_shape().h, ls.h);
      EXPECT_EQ(dec->latent_shape().w, ls.w);
      EXPECT_EQ(dec->latent_shape().c, 64);
      for (int round = 0; round < 2; ++round) {  // the decoder is reused frame after frame
        const auto y = dec->decode(data);
        ASSERT_TRUE(y) << y.error().describe();
        ASSERT_EQ(y->size(), want_y.size());
        EXPECT_EQ(std::memcmp(y->data(), want_y.data(), want_y.size()), 0);
        ASSERT_EQ(dec->z_hat().size(), want_z.size());
        EXPECT_EQ(std::memcmp(dec->z_hat().data(), want_z.data(), want_z.size()), 0);
      }
    }
  }
}

TEST_F(LatentDecoderV2Golden, CorruptStreams_Refused) {
  const auto& v = vectors.at(0);
  const Bytes z = file(v.name + ".z.rans"), y = file(v.name + ".y.rans");
  const Bytes want_y = file(v.name + ".y.i8");
  const model::TensorShape ls = latent(v);
  auto dec = LatentDecoderV2::create(bundle, ls.h, ls.w);
  ASSERT_TRUE(dec) << dec.error().describe();
  const auto expect_corrupt = [&](const Bytes& data, const char* where, const char* message) {
    const auto r = dec->decode(data);
    ASSERT_FALSE(r) << where << ": " << message;
    EXPECT_EQ(r.error().code, ErrorCode::kBadField);
    EXPECT_EQ(r.error().where, where);
    EXPECT_EQ(r.error().message, message);
  };
  // ẑ's stream with two of y's bytes: ẑ decodes whole and leaves them.
  Bytes data = stream_v2(z, y);
  data[4] = static_cast<std::uint8_t>(z.size() + 2);
  expect_corrupt(data, "z stream", "stream has trailing bytes");
  // y two bytes short: its last word is missing.
  data = stream_v2(z, Bytes(y.begin(), y.end() - 2));
  expect_corrupt(data, "y stream", "stream truncated");
  // y with two bytes more.
  Bytes longer = y;
  longer.insert(longer.end(), {0, 0});
  expect_corrupt(stream_v2(z, longer), "y stream", "stream has trailing bytes");
  // ẑ two bytes short.
  data = stream_v2(Bytes(z.begin(), z.end() - 2), y);
  const auto short_z = dec->decode(data);
  ASSERT_FALSE(short_z);
  EXPECT_EQ(short_z.error().where, "z stream");
  // A header fault is the split's refusal.
  data = stream_v2(z, y);
  data[0] = 1;
  ASSERT_FALSE(dec->decode(data));
  EXPECT_EQ(dec->decode(data).error().where, "latent stream");

  // Each byte of y flipped: refused by one of section 3's checks, or a different latent (a
  // corruption the coder cannot see); never the golden latent itself.
  std::size_t refused = 0;
  for (std::size_t i = 0; i < y.size(); ++i) {
    Bytes bad = y;
    bad[i] ^= 0x5A;
    const auto r = dec->decode(stream_v2(z, bad));
    if (!r) {
      ++refused;
      EXPECT_EQ(r.error().where, "y stream");
      EXPECT_EQ(r.error().code, ErrorCode::kBadField);
    } else {
      EXPECT_FALSE(r->size() == want_y.size() &&
                   std::memcmp(r->data(), want_y.data(), want_y.size()) == 0)
          << "byte " << i;
    }
  }
  EXPECT_GT(refused, 0u);
  // Still decodes the good stream afterwards.
  const auto good = dec->decode(stream_v2(z, y));
  ASSERT_TRUE(good) << good.error().describe();
  EXPECT_EQ(std::memcmp(good->data(), want_y.data(), want_y.size()), 0);
}

TEST_F(LatentDecoderV2Golden, Create_RefusesALatentSizeItCannotPlan) {
  const auto r = LatentDecoderV2::create(bundle, 0, 5);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().where, "scale indexer");
  // 320×240's 30×40 latent: ẑ 8×10×32.
  auto qvga = LatentDecoderV2::create(bundle, 30, 40);
  ASSERT_TRUE(qvga) << qvga.error().describe();
  EXPECT_EQ(qvga->z_shape().h, 8);
  EXPECT_EQ(qvga->z_shape().w, 10);
  EXPECT_EQ(qvga->z_shape().c, 32);
}

}  // namespace
}  // namespace edgegrasp::int8::codec
