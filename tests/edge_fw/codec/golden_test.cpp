// The golden vectors: image → int8 latent → bitstream, bit for bit, on every Isa of this target,
// for both golden sets: models/golden/ (random weights, four sizes, narrow tables with escapes)
// and models/golden/trained/ (the shipped operating point 0). The lists come from each set's
// vectors.json, so a regenerated set is followed without editing the test.
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>

#include "edgegrasp/edge_fw/codec/latent_coder.hpp"
#include "edgegrasp/edge_fw/result.hpp"
#include "edgegrasp/int8/kernels/requantize.hpp"
#include "edgegrasp/int8/model/graph_runner.hpp"
#include "edgegrasp/int8/model/model_loader.hpp"
#include "edgegrasp/test_support/golden_files.hpp"

namespace edgegrasp::edge_fw {
namespace {

using test_support::read_file;

struct GoldenSet {
  const char* subdir;  // under models/golden/
  const char* model;
};
constexpr GoldenSet kSets[] = {{"", "random_model.egm"}, {"trained/", "encoder_0.egm"}};

std::string dir_of(const GoldenSet& g) {
  return test_support::golden_dir() + g.subdir;
}

int8::model::ModelFile load(const GoldenSet& g) {
  const auto bytes = read_file(dir_of(g) + g.model);
  Result<int8::model::ModelFile> r = int8::model::load_model(bytes);
  if (!r) throw std::runtime_error(std::string(g.model) + " refused: " + r.error().describe());
  return std::move(r).value();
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

bool same(std::span<const std::int8_t> got, const std::vector<std::uint8_t>& want) {
  return got.size() == want.size() &&
         std::equal(got.begin(), got.end(), want.begin(), [](std::int8_t a, std::uint8_t b) {
           return static_cast<std::uint8_t>(a) == b;
         });
}

class Golden : public ::testing::TestWithParam<GoldenSet> {};

TEST_P(Golden, ModelLoads_WithTheRecordedModelId) {
  const int8::model::ModelFile m = load(GetParam());
  EXPECT_EQ(hex(m.model_id), test_support::read_golden_index(dir_of(GetParam())).model_id);
}

// Given the tiny image, every intermediate tensor equals the Python reference's: a kernel that
// disagrees is named by the first tensor that differs.
TEST_P(Golden, TinyImage_EveryTensorMatches) {
  const int8::model::ModelFile m = load(GetParam());
  const auto rgb = read_file(dir_of(GetParam()) + "tiny_29x37.rgb");
  for (const int8::kernels::Isa isa : int8::kernels::supported_isas()) {
    auto enc = int8::model::GraphRunner::create(m, 29, 37, isa,
                                                {.plan = int8::model::ArenaPlan::kKeepAll});
    ASSERT_TRUE(enc) << enc.error().describe();
    ASSERT_TRUE(enc->run(rgb));
    for (std::uint32_t t = 0; t < m.tensors.size(); ++t) {
      const auto want = read_file(dir_of(GetParam()) + "tiny_29x37.t" + std::to_string(t) + ".i8");
      EXPECT_TRUE(same(enc->tensor(t), want))
          << int8::kernels::isa_name(isa) << ": tensor " << t << " differs";
    }
  }
}

// Given each golden image, the latent and the bitstream equal the recorded files exactly.
TEST_P(Golden, EveryImage_LatentAndBitstreamMatch) {
  const int8::model::ModelFile m = load(GetParam());
  const test_support::GoldenIndex index = test_support::read_golden_index(dir_of(GetParam()));
  ASSERT_GE(index.vectors.size(), 2u);
  for (const auto& v : index.vectors) {
    SCOPED_TRACE(v.name);
    const std::string base = dir_of(GetParam()) + v.name;
    const auto rgb = read_file(base + ".rgb");
    const auto want_latent = read_file(base + ".latent.i8");
    const auto want_stream = read_file(base + ".rans");
    ASSERT_EQ(rgb.size(), static_cast<std::size_t>(v.height * v.width * 3));
    for (const int8::kernels::Isa isa : int8::kernels::supported_isas()) {
      // The default split (large ops shared, small ones on worker 0) and every op split.
      const int8::model::RunnerOptions variants[] = {
          {.threads = 1},
          {.threads = 2},
          {.threads = 3},
          {.threads = 3, .min_split_work = 0, .measured_fallback = false}};
      for (const int8::model::RunnerOptions& options : variants) {
        const std::string what = std::string(int8::kernels::isa_name(isa)) + ", " +
                                 std::to_string(options.threads) + " threads, split " +
                                 std::to_string(options.min_split_work);
        auto enc = int8::model::GraphRunner::create(m, v.height, v.width, isa, options);
        ASSERT_TRUE(enc) << enc.error().describe();
        EXPECT_EQ(enc->latent_shape().h, v.latent_h);
        EXPECT_EQ(enc->latent_shape().w, v.latent_w);
        const auto run = enc->run(rgb);
        ASSERT_TRUE(run) << run.error().describe();
        const std::span<const std::int8_t> latent = *run;
        EXPECT_TRUE(same(latent, want_latent)) << what << ": latent differs";
        std::vector<std::uint8_t> stream(codec::max_bitstream_bytes(latent.size()));
        const auto r = codec::encode_latent(latent, m.tables, stream);
        ASSERT_EQ(r.error, entropy::Error::kOk);
        stream.resize(r.bytes);
        EXPECT_EQ(stream, want_stream) << what << ": bitstream differs";
      }
    }
  }
}

// fixed_point.txt: the section 1 helpers on the reference's edge cases, one per line.
TEST_P(Golden, FixedPointEdgeCases_MatchTheReference) {
  std::ifstream f(dir_of(GetParam()) + "fixed_point.txt");
  ASSERT_TRUE(f) << "fixed_point.txt missing";
  std::size_t lines = 0;
  for (std::string line; std::getline(f, line);) {
    if (line.empty()) continue;
    std::istringstream in(line);
    std::string op;
    std::int64_t a = 0, b = 0, c = 0, want = 0;
    in >> op >> a >> b;
    const auto i32 = [](std::int64_t v) { return static_cast<std::int32_t>(v); };
    if (op == "requantize") {
      in >> c >> want;
      EXPECT_EQ(int8::kernels::requantize(i32(a), i32(b), i32(c)), want) << line;
    } else {
      in >> want;
      const std::int64_t got = op == "srdhm" ? int8::kernels::srdhm(i32(a), i32(b))
                                             : int8::kernels::rdbpot(i32(a), i32(b));
      EXPECT_EQ(got, want) << line;
    }
    ++lines;
  }
  EXPECT_GT(lines, 100u);
}

INSTANTIATE_TEST_SUITE_P(Sets, Golden, ::testing::ValuesIn(kSets),
                         [](const ::testing::TestParamInfo<GoldenSet>& param_info) {
                           return std::string(param_info.param.subdir).empty()
                                      ? std::string("Random")
                                      : std::string("Trained");
                         });

}  // namespace
}  // namespace edgegrasp::edge_fw
