// The golden vectors: image → int8 latent → bitstream, bit for bit, on every Isa of this target.
#include <gtest/gtest.h>

#include <cstdio>
#include <string>

#include "edgegrasp/edge_fw/codec/latent_coder.hpp"
#include "edgegrasp/edge_fw/model/encoder.hpp"
#include "edgegrasp/edge_fw/model/model_loader.hpp"
#include "golden_files.hpp"

namespace edgegrasp::edge_fw {
namespace {

using test::golden_dir;
using test::read_file;

model::ModelFile load_golden_model() {
  const auto bytes = read_file(golden_dir() + "random_model.egm");
  model::LoadResult r = model::load_model(bytes);
  if (!r.model) throw std::runtime_error("golden model refused: " + r.describe());
  return std::move(*r.model);
}

std::string hex(const std::array<std::uint8_t, 8>& id) {
  std::string s;
  char buf[3];
  for (const std::uint8_t b : id) {
    std::snprintf(buf, sizeof buf, "%02x", b);
    s += buf;
  }
  return s;
}

TEST(Golden, ModelLoads_WithTheRecordedModelId) {
  const model::ModelFile m = load_golden_model();
  EXPECT_EQ(hex(m.model_id), test::kGoldenModelId);
  EXPECT_EQ(m.latent_channels(), 64u);
  EXPECT_EQ(m.downsample, 8);
}

// Given the tiny image, every intermediate tensor equals the Python reference's: a kernel that
// disagrees is named by the first tensor that differs.
TEST(Golden, TinyImage_EveryTensorMatches) {
  const model::ModelFile m = load_golden_model();
  const auto rgb = read_file(golden_dir() + "tiny_29x37.rgb");
  for (const kernels::Isa isa : kernels::supported_isas()) {
    std::string err;
    auto enc = model::Encoder::create(m, 29, 37, isa, &err, model::Encoder::Plan::kKeepAll);
    ASSERT_TRUE(enc) << err;
    ASSERT_FALSE(enc->encode(rgb).empty());
    for (std::uint32_t t = 0; t < m.tensors.size(); ++t) {
      const auto want = read_file(golden_dir() + "tiny_29x37.t" + std::to_string(t) + ".i8");
      const auto got = enc->tensor(t);
      ASSERT_EQ(got.size(), want.size()) << "tensor " << t;
      EXPECT_TRUE(std::equal(
          got.begin(), got.end(), want.begin(),
          [](std::int8_t a, std::uint8_t b) { return static_cast<std::uint8_t>(a) == b; }))
          << kernels::isa_name(isa) << ": tensor " << t << " differs";
    }
  }
}

// Given each golden image, the latent and the bitstream equal the recorded files exactly.
TEST(Golden, EveryImage_LatentAndBitstreamMatch) {
  const model::ModelFile m = load_golden_model();
  for (const auto& v : test::kGoldenVectors) {
    const auto rgb = read_file(golden_dir() + v.name + ".rgb");
    const auto want_latent = read_file(golden_dir() + v.name + ".latent.i8");
    const auto want_stream = read_file(golden_dir() + v.name + ".rans");
    ASSERT_EQ(rgb.size(), static_cast<std::size_t>(v.height * v.width * 3)) << v.name;
    for (const kernels::Isa isa : kernels::supported_isas()) {
      std::string err;
      auto enc = model::Encoder::create(m, v.height, v.width, isa, &err);
      ASSERT_TRUE(enc) << err;
      EXPECT_EQ(enc->latent_shape().h, v.latent_h);
      EXPECT_EQ(enc->latent_shape().w, v.latent_w);
      const auto latent = enc->encode(rgb);
      ASSERT_EQ(latent.size(), want_latent.size()) << v.name;
      EXPECT_TRUE(std::equal(
          latent.begin(), latent.end(), want_latent.begin(),
          [](std::int8_t a, std::uint8_t b) { return static_cast<std::uint8_t>(a) == b; }))
          << kernels::isa_name(isa) << " " << v.name << ": latent differs";
      std::vector<std::uint8_t> stream(codec::max_bitstream_bytes(latent.size()));
      const auto r = codec::encode_latent(latent, m.tables, stream);
      ASSERT_EQ(r.error, entropy::Error::kOk);
      stream.resize(r.bytes);
      EXPECT_EQ(stream, want_stream)
          << kernels::isa_name(isa) << " " << v.name << ": bitstream differs";
    }
  }
}

}  // namespace
}  // namespace edgegrasp::edge_fw
