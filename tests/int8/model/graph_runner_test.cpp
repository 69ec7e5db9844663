// The graph runner's refusals: each names its code, where and the offending value, and a refused
// frame leaves the arena as it was. The shape planner without an arena (plan_tensor_shapes,
// plan_latent_shape) agrees with the runner and with the golden vectors.
#include <gtest/gtest.h>

#include <algorithm>
#include <string>
#include <utility>
#include <vector>

#include "edgegrasp/int8/model/graph_runner.hpp"
#include "edgegrasp/int8/model/model_loader.hpp"
#include "edgegrasp/test_support/golden_files.hpp"

namespace edgegrasp::int8 {
namespace {

// Given a runner for 29×37, a frame one byte short is refused with its size, and the previous
// frame's latent is left as it was.
TEST(GraphRunner, WrongFrameSize_IsRefusedWithoutTouchingTheArena) {
  const auto bytes = test_support::read_file(test_support::golden_dir() + "random_model.egm");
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

// Given the golden sets' vectors, the latent shape planned without a runner is the one the
// golden writer recorded (vectors.json), for the random model and the shipped point 0.
TEST(PlanLatentShape, GoldenVectors_GetTheRecordedLatentShape) {
  for (const std::string& dir :
       {test_support::golden_dir(), test_support::golden_dir() + "trained/"}) {
    const auto index = test_support::read_golden_index(dir);
    const std::string egm =
        dir == test_support::golden_dir() ? "random_model.egm" : "encoder_0.egm";
    const auto m = model::load_model_file(dir + egm);
    ASSERT_TRUE(m) << m.error().describe();
    for (const auto& v : index.vectors) {
      const auto shape = model::plan_latent_shape(*m, v.height, v.width);
      ASSERT_TRUE(shape) << v.name << ": " << shape.error().describe();
      EXPECT_EQ(shape->h, v.latent_h) << dir << v.name;
      EXPECT_EQ(shape->w, v.latent_w) << dir << v.name;
      EXPECT_EQ(shape->c, m->latent_op().params.out_ch) << dir << v.name;
    }
  }
}

// Given sizes from 1×1 to the largest, every tensor's planned shape is the runner's, and where the
// runner refuses a size the planner refuses it with the same description.
TEST(PlanLatentShape, EverySize_AgreesWithTheRunner) {
  const auto m = model::load_model_file(test_support::golden_dir() + "random_model.egm");
  ASSERT_TRUE(m) << m.error().describe();
  std::size_t refused = 0;
  for (const auto& [h, w] : std::vector<std::pair<int, int>>{{0, 37},
                                                             {1, 1},
                                                             {3, 5},
                                                             {8, 8},
                                                             {29, 37},
                                                             {48, 64},
                                                             {150, 210},
                                                             {240, 320},
                                                             {8193, 8}}) {
    const auto shapes = model::plan_tensor_shapes(*m, h, w);
    const auto latent = model::plan_latent_shape(*m, h, w);
    const auto runner = model::GraphRunner::create(*m, h, w, kernels::best_isa());
    ASSERT_EQ(shapes.ok(), runner.ok()) << h << "x" << w;
    ASSERT_EQ(latent.ok(), runner.ok()) << h << "x" << w;
    if (!runner) {
      ++refused;
      EXPECT_EQ(shapes.error().code, runner.error().code);
      EXPECT_EQ(shapes.error().describe(), runner.error().describe());
      EXPECT_EQ(latent.error().describe(), runner.error().describe());
      continue;
    }
    ASSERT_EQ(shapes->size(), m->tensors.size());
    for (std::uint32_t t = 0; t < shapes->size(); ++t) {
      const auto a = (*shapes)[t];
      const auto b = runner->tensor_shape(t);
      EXPECT_TRUE(a.h == b.h && a.w == b.w && a.c == b.c) << h << "x" << w << " tensor " << t;
    }
    EXPECT_EQ(latent->elements(), runner->latent_shape().elements()) << h << "x" << w;
    EXPECT_EQ(latent->h, runner->latent_shape().h) << h << "x" << w;
  }
  EXPECT_GE(refused, 2u);  // 0×37 and 8193×8 at least
}

}  // namespace
}  // namespace edgegrasp::int8
