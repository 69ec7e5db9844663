// Codec v2's golden vectors (tests/data/codec_v2/, training/codec/golden_v2.py), bit for bit on
// every Isa of this target and on one and two threads: image → y (the v1 random model) → h_a →
// ẑ → h_s (its grid cropped to the latent before the last conv) → v → scale indices k, every
// intermediate tensor of both hyper networks, ẑ's bitstream (factorized tables) and y's (the 64
// scale tables indexed by k); then the decoder's side: both streams decode, and h_s on the decoded
// ẑ gives the same k.
#include <gtest/gtest.h>

#include <cstring>
#include <string>
#include <vector>

#include "edgegrasp/edge_fw/codec/latent_coder.hpp"
#include "edgegrasp/edge_fw/result.hpp"
#include "edgegrasp/entropy/rans_decoder.hpp"
#include "edgegrasp/entropy/rans_indexed.hpp"
#include "edgegrasp/int8/codec/hyperprior.hpp"
#include "edgegrasp/int8/model/graph_runner.hpp"
#include "edgegrasp/int8/model/model_loader.hpp"
#include "edgegrasp/test_support/codec_v2_files.hpp"
#include "edgegrasp/test_support/golden_files.hpp"

namespace edgegrasp::edge_fw {
namespace {

using test_support::read_file;
using Bytes = std::vector<std::uint8_t>;

std::string data_dir() {
  return test_support::codec_v2_dir();
}

int8::model::ModelFile load(const std::string& path) {
  auto r = int8::model::load_model(read_file(path));
  if (!r) throw std::runtime_error(path + " refused: " + r.error().describe());
  return std::move(r).value();
}

template <class T>
bool same(std::span<const T> got, const Bytes& want) {
  return got.size() == want.size() && std::memcmp(got.data(), want.data(), want.size()) == 0;
}

// The 64 scale tables: consecutive ENTR records (i32 min_c, u32 n_c, u16[n_c + 1], pad to 4).
entropy::CodingTables scale_tables() {
  const Bytes b =
      read_file(std::string(EDGEGRASP_SOURCE_DIR) + "/tests/data/entropy/indexed/tables.bin");
  const auto le32 = [&](std::size_t at) {
    if (at + 4 > b.size()) throw std::runtime_error("tables.bin truncated");
    std::uint32_t v;
    std::memcpy(&v, b.data() + at, 4);  // the targets are little-endian, as the file
    return v;
  };
  std::vector<std::vector<std::uint16_t>> freqs;
  std::vector<entropy::ChannelTableView> views;
  std::vector<std::int32_t> mins;
  for (std::size_t at = 0; at < b.size();) {
    mins.push_back(static_cast<std::int32_t>(le32(at)));
    const std::uint32_t n = le32(at + 4);
    at += 8;
    if (n > 256 || at + 2 * (n + 1) > b.size()) throw std::runtime_error("bad table record");
    freqs.emplace_back(n + 1);
    std::memcpy(freqs.back().data(), b.data() + at, 2 * (n + 1));
    at += (2 * (n + 1) + 3) / 4 * 4;
  }
  for (std::size_t k = 0; k < freqs.size(); ++k) views.push_back({mins[k], freqs[k]});
  entropy::CodingTables t;
  if (t.assign(views).error != entropy::Error::kOk) throw std::runtime_error("bad scale table");
  return t;
}

using Vector = test_support::CodecV2Vector;

class CodecV2Golden : public ::testing::Test {
 protected:
  int8::model::ModelFile encoder = load(test_support::golden_dir() + "random_model.egm");
  int8::model::ModelFile h_a = load(data_dir() + "hyper_encoder.egm");
  int8::model::ModelFile h_s = load(data_dir() + "hyper_decoder.egm");
  entropy::CodingTables tables = scale_tables();
  std::vector<Vector> vectors = test_support::read_codec_v2_vectors();
};

// Every tensor 1 … n − 2 of a hyper network (0 is its input, n − 1 its output) equals its file.
// Net: GraphRunner or int8::codec::ScaleIndexer (tensor(t) by the file's tensor ids).
template <class Net>
void expect_intermediates(const Net& r, const int8::model::ModelFile& m, const std::string& prefix,
                          const std::string& what) {
  for (std::uint32_t t = 1; t + 1 < m.tensors.size(); ++t) {
    const std::string file = prefix + ".t" + std::to_string(t) + ".i8";
    EXPECT_TRUE(same(r.tensor(t), read_file(data_dir() + file))) << what << ": " << file;
  }
}

TEST_F(CodecV2Golden, EveryTensorAndBothBitstreams_BitExactOnEveryIsaAndThreadCount) {
  ASSERT_EQ(vectors.size(), 3u);  // 8×8, 12×16 and 5×7 latents (the last makes h_s crop)
  ASSERT_EQ(tables.channels(), int8::codec::kScaleLevels);
  for (const Vector& vec : vectors) {
    const std::string base = data_dir() + vec.name;
    const Bytes rgb = read_file(base + ".rgb");
    const Bytes want_y = read_file(base + ".y.i8"), want_z = read_file(base + ".z.i8");
    const Bytes want_v = read_file(base + ".v.i8"), want_k = read_file(base + ".k.u8");
    const Bytes want_z_stream = read_file(base + ".z.rans");
    const Bytes want_y_stream = read_file(base + ".y.rans");
    for (const int8::kernels::Isa isa : int8::kernels::supported_isas()) {
      for (const std::uint32_t threads : {1u, 2u}) {
        const std::string what = vec.name + ", " + std::string(int8::kernels::isa_name(isa)) +
                                 ", " + std::to_string(threads) + " thread(s)";
        SCOPED_TRACE(what);
        const int8::model::RunnerOptions opt{.plan = int8::model::ArenaPlan::kKeepAll,
                                             .threads = threads,
                                             .min_split_work = 0,
                                             .measured_fallback = false};
        auto enc = int8::model::GraphRunner::create(encoder, vec.height, vec.width, isa, opt);
        ASSERT_TRUE(enc) << enc.error().describe();
        const auto y = enc->run(rgb);
        ASSERT_TRUE(y) << y.error().describe();
        ASSERT_TRUE(same(*y, want_y));
        const int8::model::TensorShape ys = enc->latent_shape();

        auto ha = int8::codec::HyperEncoder::create(h_a, ys.h, ys.w, isa, opt);
        ASSERT_TRUE(ha) << ha.error().describe();
        const auto z = ha->run(*y);
        ASSERT_TRUE(z) << z.error().describe();
        EXPECT_TRUE(same(*z, want_z));
        expect_intermediates(ha->runner(), h_a, vec.name + ".ha", what);

        auto si = int8::codec::ScaleIndexer::create(h_s, ys.h, ys.w, isa, opt);
        ASSERT_TRUE(si) << si.error().describe();
        const auto k = si->run(*z);
        ASSERT_TRUE(k) << k.error().describe();
        EXPECT_TRUE(same(si->codes(), want_v));
        EXPECT_TRUE(same(*k, want_k));
        expect_intermediates(*si, h_s, vec.name + ".hs", what);

        Bytes z_stream(codec::max_bitstream_bytes(z->size()));
        const auto ez = codec::encode_latent(*z, ha->z_tables(), z_stream);
        ASSERT_EQ(ez.error, entropy::Error::kOk);
        z_stream.resize(ez.bytes);
        EXPECT_EQ(z_stream, want_z_stream);
        Bytes y_stream(codec::max_bitstream_bytes(y->size()));
        const auto ey = entropy::rans_encode_indexed(*y, *k, tables, y_stream);
        ASSERT_EQ(ey.error, entropy::Error::kOk);
        y_stream.resize(ey.bytes);
        EXPECT_EQ(y_stream, want_y_stream);

        // The decoder's side: ẑ from its stream, k again from h_s, then y.
        std::vector<std::int8_t> z_dec(z->size()), y_dec(y->size());
        ASSERT_EQ(entropy::rans_decode(want_z_stream, ha->z_tables(), z_dec).error,
                  entropy::Error::kOk);
        const std::vector<std::uint8_t> k_enc(k->begin(), k->end());
        const auto k_dec = si->run(z_dec);
        ASSERT_TRUE(k_dec);
        EXPECT_TRUE(std::equal(k_dec->begin(), k_dec->end(), k_enc.begin(), k_enc.end()));
        ASSERT_EQ(entropy::rans_decode_indexed(want_y_stream, *k_dec, tables, y_dec).error,
                  entropy::Error::kOk);
        EXPECT_TRUE(same(std::span<const std::int8_t>(y_dec), want_y));
      }
    }
  }
}

// Given the hyper networks, the wrappers refuse what they cannot run (an RGB model; as h_s, a
// network that does not upsample or does not end in CONV → D2S → CONV; a ẑ or y of the wrong
// size), and size ẑ for any latent, 320×240's 30×40 included (ẑ 8×10, h_s's grid 32×40 cropped).
TEST_F(CodecV2Golden, SizesAndRefusals) {
  const int8::kernels::Isa isa = int8::kernels::best_isa();
  const auto rgb_model = int8::codec::HyperEncoder::create(encoder, 8, 8, isa);
  ASSERT_FALSE(rgb_model);
  EXPECT_EQ(rgb_model.error().code, ErrorCode::kInvalidArgument);
  const auto rgb_hs = int8::codec::ScaleIndexer::create(encoder, 8, 8, isa);
  ASSERT_FALSE(rgb_hs);
  EXPECT_EQ(rgb_hs.error().describe(),
            "scale indexer: the model's input is not an int8 tensor (input_kind 1)");
  const auto h_a_as_hs = int8::codec::ScaleIndexer::create(h_a, 8, 8, isa);
  ASSERT_FALSE(h_a_as_hs);
  EXPECT_EQ(h_a_as_hs.error().describe(),
            "scale indexer: the model does not upsample both axes by one whole factor");
  int8::model::ModelFile no_d2s_last = h_s;  // without its last conv: ends in CONV → D2S
  no_d2s_last.ops.pop_back();
  const auto bad_tail = int8::codec::ScaleIndexer::create(no_d2s_last, 8, 8, isa);
  ASSERT_FALSE(bad_tail);
  EXPECT_EQ(bad_tail.error().describe(),
            "scale indexer: the model's last ops are not CONV -> D2S -> CONV");

  auto qvga = int8::codec::ScaleIndexer::create(h_s, 30, 40, isa);
  ASSERT_TRUE(qvga) << qvga.error().describe();
  EXPECT_EQ(qvga->z_shape().h, 8);
  EXPECT_EQ(qvga->z_shape().w, 10);
  // MACs as hyperprior.mac_count(240, 320) counts them: h_s 80 527 360 (its 1/8 conv on the
  // cropped 30×40, not the 32×40 grid), h_a 56 770 560.
  EXPECT_EQ(qvga->macs(), 80'527'360u);
  const auto k = qvga->run(std::vector<std::int8_t>(8 * 10 * 32, 1));
  ASSERT_TRUE(k) << k.error().describe();
  EXPECT_EQ(k->size(), 30u * 40u * 64u);
  auto ha_qvga = int8::codec::HyperEncoder::create(h_a, 30, 40, isa);
  ASSERT_TRUE(ha_qvga) << ha_qvga.error().describe();
  EXPECT_EQ(ha_qvga->z_shape().h, 8);
  EXPECT_EQ(ha_qvga->z_shape().w, 10);
  EXPECT_EQ(ha_qvga->runner().macs(), 56'770'560u);

  auto si = int8::codec::ScaleIndexer::create(h_s, 8, 12, isa);
  ASSERT_TRUE(si) << si.error().describe();
  const std::vector<std::int8_t> short_z(2 * 3 * 32 - 1);
  const auto refused = si->run(short_z);
  ASSERT_FALSE(refused);
  EXPECT_EQ(refused.error().describe(), "input: tensor of 191 values, expected 2x3x32");
  auto ha = int8::codec::HyperEncoder::create(h_a, 8, 12, isa);
  ASSERT_TRUE(ha) << ha.error().describe();
  EXPECT_FALSE(ha->run(std::vector<std::int8_t>(8 * 12 * 64 + 1)));
}

}  // namespace
}  // namespace edgegrasp::edge_fw
