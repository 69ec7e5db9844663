// Both backends against PyTorch's own outputs on golden inputs, and against each other.
#include "edgegrasp/server/infer/backend.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "tensor_file.hpp"

namespace ei = edgegrasp::server::infer;
using edgegrasp::test::max_abs_diff;
using edgegrasp::test::read_tensor_file;

namespace {

const std::string kDir = EDGEGRASP_TINY_MODELS;

ei::BackendOptions options(const std::string& kind) {
  ei::BackendOptions o;
  o.kind = kind;
  const std::string ext = kind == "torch" ? ".pt" : ".onnx";
  o.graphs[0] = {kDir + "/tiny_decoder" + ext, {}, {}};
  o.graphs[1] = {kDir + "/tiny_backbone" + ext, {"image"}, {"features", "objectness"}};
  o.threads = 1;
  return o;
}

std::vector<std::string> kinds() {
  std::vector<std::string> k{"opencv"};
  if (ei::torch_backend_available()) k.push_back("torch");
  return k;
}

// float32 conv/sigmoid in a different order of summation: 1e-5 absolute on values in [0, 1].
constexpr float kTolerance = 1e-5f;

}  // namespace

TEST(Backend, Decoder_MatchesPyTorchOnGoldenLatents) {
  const auto in = read_tensor_file(kDir + "/decoder_in.bin");
  const auto want = read_tensor_file(kDir + "/decoder_out.bin");
  for (const auto& kind : kinds()) {
    auto b = ei::make_backend(options(kind));
    ASSERT_TRUE(b->has(ei::Graph::kDecoder));
    EXPECT_FALSE(b->has(ei::Graph::kRoiHead));
    const auto out = b->run(ei::Graph::kDecoder, std::span<const ei::Tensor>(&in, 1));
    ASSERT_EQ(out.size(), 1U) << kind;
    EXPECT_EQ(out[0].shape, want.shape) << kind;
    EXPECT_LT(max_abs_diff(out[0], want), kTolerance) << kind;
  }
}

TEST(Backend, Backbone_TwoOutputsInDeclaredOrderMatchPyTorch) {
  const auto in = read_tensor_file(kDir + "/backbone_in.bin");
  const auto f = read_tensor_file(kDir + "/backbone_out0.bin");
  const auto o = read_tensor_file(kDir + "/backbone_out1.bin");
  for (const auto& kind : kinds()) {
    auto b = ei::make_backend(options(kind));
    const auto out = b->run(ei::Graph::kBackbone, std::span<const ei::Tensor>(&in, 1));
    ASSERT_EQ(out.size(), 2U) << kind;
    EXPECT_LT(max_abs_diff(out[0], f), kTolerance) << kind;
    EXPECT_LT(max_abs_diff(out[1], o), kTolerance) << kind;
  }
}

TEST(Backend, TorchAndOpenCv_AgreeOnTheSameInput) {
  if (!ei::torch_backend_available()) GTEST_SKIP() << "built without LibTorch";
  const auto in = read_tensor_file(kDir + "/decoder_in.bin");
  auto t = ei::make_backend(options("torch"));
  auto c = ei::make_backend(options("opencv"));
  const auto a = t->run(ei::Graph::kDecoder, std::span<const ei::Tensor>(&in, 1));
  const auto b = c->run(ei::Graph::kDecoder, std::span<const ei::Tensor>(&in, 1));
  EXPECT_LT(max_abs_diff(a[0], b[0]), kTolerance);
}

// Given a batch of 2, when each latent is run alone, then the results equal the batch's slices.
TEST(Backend, Decoder_BatchOfTwoEqualsTwoSingleRuns) {
  const auto in = read_tensor_file(kDir + "/decoder_in.bin");
  for (const auto& kind : kinds()) {
    auto b = ei::make_backend(options(kind));
    const auto batch = b->run(ei::Graph::kDecoder, std::span<const ei::Tensor>(&in, 1))[0];
    const auto per = in.size() / 2;
    for (std::int64_t n = 0; n < 2; ++n) {
      ei::Tensor one({1, in.shape[1], in.shape[2], in.shape[3]});
      std::copy_n(in.data.begin() + n * static_cast<std::int64_t>(per), per, one.data.begin());
      const auto single = b->run(ei::Graph::kDecoder, std::span<const ei::Tensor>(&one, 1))[0];
      const auto out_per = single.size();
      float diff = 0;
      for (std::size_t i = 0; i < out_per; ++i) {
        diff = std::max(
            diff, std::abs(single.data[i] - batch.data[static_cast<std::size_t>(n) * out_per + i]));
      }
      EXPECT_LT(diff, kTolerance) << kind << " image " << n;
    }
  }
}

TEST(Backend, Load_MissingFileNamesTheFile) {
  for (const auto& kind : kinds()) {
    auto o = options(kind);
    o.graphs[0].path = "/nonexistent/decoder.bin";
    try {
      (void)ei::make_backend(o);
      FAIL() << kind << " loaded a missing file";
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find("/nonexistent/decoder.bin"), std::string::npos)
          << e.what();
    }
  }
}

TEST(Backend, Run_GraphNotLoadedThrows) {
  for (const auto& kind : kinds()) {
    auto b = ei::make_backend(options(kind));
    const ei::Tensor in({1, 3, 4, 4});
    EXPECT_THROW((void)b->run(ei::Graph::kRoiHead, std::span<const ei::Tensor>(&in, 1)),
                 std::runtime_error)
        << kind;
  }
}

TEST(Backend, Make_UnknownKindRefused) {
  ei::BackendOptions o;
  o.kind = "tensorrt";
  EXPECT_THROW((void)ei::make_backend(o), std::runtime_error);
}
