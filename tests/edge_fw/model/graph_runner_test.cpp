// The graph runner's refusals: each names its code, where and the offending value, and a refused
// frame leaves the arena as it was.
#include <gtest/gtest.h>

#include <algorithm>
#include <vector>

#include "../golden_files.hpp"
#include "edgegrasp/edge_fw/model/graph_runner.hpp"
#include "edgegrasp/edge_fw/model/model_loader.hpp"

namespace edgegrasp::edge_fw {
namespace {

// Given a runner for 29×37, a frame one byte short is refused with its size, and the previous
// frame's latent is left as it was.
TEST(GraphRunner, WrongFrameSize_IsRefusedWithoutTouchingTheArena) {
  const auto bytes = test::read_file(test::golden_dir() + "random_model.egm");
  Result<model::ModelFile> r = model::load_model(bytes);
  ASSERT_TRUE(r);
  auto enc = model::GraphRunner::create(*r, 29, 37, kernels::best_isa());
  ASSERT_TRUE(enc) << enc.error().describe();
  const std::vector<std::uint8_t> frame(29 * 37 * 3, 200);
  const auto good = enc->run(frame);
  ASSERT_TRUE(good);
  const std::vector<std::int8_t> before(good->begin(), good->end());
  const std::vector<std::uint8_t> short_frame(29 * 37 * 3 - 1);
  const auto refused = enc->run(short_frame);
  ASSERT_FALSE(refused);
  EXPECT_EQ(refused.error().code, ErrorCode::kInvalidArgument);
  EXPECT_EQ(refused.error().describe(), "input: image of 3218 bytes, expected 29x37x3");
  const auto latent = enc->tensor(r->latent_op().out_tensor);
  EXPECT_TRUE(std::equal(latent.begin(), latent.end(), before.begin(), before.end()));
  const auto zero = model::GraphRunner::create(*r, 0, 37, kernels::best_isa());
  ASSERT_FALSE(zero);
  EXPECT_EQ(zero.error().describe(), "arguments: input size 0x37 outside 1..8192");
}

}  // namespace
}  // namespace edgegrasp::edge_fw
