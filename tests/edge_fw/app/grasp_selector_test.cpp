// The last gate before the gripper: a stale, out-of-range, low-scored or non-finite grasp never
// gets through; the best acceptable one does.
#include "edgegrasp/edge_fw/app/grasp_selector.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

namespace app = edgegrasp::edge_fw::app;
namespace ep = edgegrasp::protocol;
using namespace std::chrono_literals;

namespace {

ep::Grasp grasp(float width_px, float score) {
  ep::Grasp g;
  g.cx = 160;
  g.cy = 120;
  g.width = width_px;
  g.height = 10;
  g.score = score;
  return g;
}

// 1 px = 1 mm: the test's calibration.
const app::OpeningMm kOneToOne = [](const ep::Grasp& g) -> std::optional<double> {
  return static_cast<double>(g.width);
};

}  // namespace

TEST(GraspSelector, Select_BestScoredGraspInRange) {
  const std::vector<ep::Grasp> gs{grasp(40, 0.7F), grasp(30, 0.9F), grasp(50, 0.8F)};
  const auto s = app::select_grasp(gs, 10ms, {}, kOneToOne);
  ASSERT_TRUE(s.index);
  EXPECT_EQ(*s.index, 1u);
  EXPECT_DOUBLE_EQ(s.opening_mm, 30.0);
  EXPECT_EQ(s.refusal, app::Refusal::kNone);
}

TEST(GraspSelector, Select_StaleFrameRefused) {
  const std::vector<ep::Grasp> gs{grasp(40, 0.9F)};
  app::SelectorLimits limits;
  limits.max_age = 200ms;
  EXPECT_EQ(app::select_grasp(gs, 201ms, limits, kOneToOne).refusal, app::Refusal::kStale);
  EXPECT_FALSE(app::select_grasp(gs, 201ms, limits, kOneToOne).index);
  EXPECT_TRUE(app::select_grasp(gs, 200ms, limits, kOneToOne).index);
}

TEST(GraspSelector, Select_FrameFromTheFutureRefused) {
  const std::vector<ep::Grasp> gs{grasp(40, 0.9F)};
  EXPECT_EQ(app::select_grasp(gs, -1ms, {}, kOneToOne).refusal, app::Refusal::kStale);
}

TEST(GraspSelector, Select_OutOfRangeOpeningsNeverChosen) {
  app::SelectorLimits limits;
  limits.min_opening_mm = 5;
  limits.max_opening_mm = 85;
  const std::vector<ep::Grasp> gs{grasp(120, 0.99F), grasp(2, 0.95F), grasp(60, 0.6F)};
  const auto s = app::select_grasp(gs, 0ms, limits, kOneToOne);
  ASSERT_TRUE(s.index);
  EXPECT_EQ(*s.index, 2u);  // the only one in range, although scored lowest
  const std::vector<ep::Grasp> none{grasp(120, 0.99F), grasp(85.5F, 0.9F)};
  const auto r = app::select_grasp(none, 0ms, limits, kOneToOne);
  EXPECT_FALSE(r.index);
  EXPECT_EQ(r.refusal, app::Refusal::kOutOfRange);
}

TEST(GraspSelector, Select_UnconvertibleGraspIsOutOfRange) {
  const std::vector<ep::Grasp> gs{grasp(40, 0.9F)};
  const auto r = app::select_grasp(gs, 0ms, {}, [](const ep::Grasp&) -> std::optional<double> {
    return std::nullopt;  // e.g. its ray misses the table
  });
  EXPECT_FALSE(r.index);
  EXPECT_EQ(r.refusal, app::Refusal::kOutOfRange);
}

TEST(GraspSelector, Select_NaNAndInfinityNeverChosen) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float inf = std::numeric_limits<float>::infinity();
  auto a = grasp(40, 0.99F);
  a.cx = nan;
  auto b = grasp(40, 0.99F);
  b.angle = inf;
  auto c = grasp(nan, 0.99F);
  auto d = grasp(40, nan);
  const std::vector<ep::Grasp> gs{a, b, c, d};
  const auto r = app::select_grasp(gs, 0ms, {}, kOneToOne);
  EXPECT_FALSE(r.index);
  EXPECT_EQ(r.refusal, app::Refusal::kNotFinite);
  // A finite grasp whose conversion yields NaN is refused too.
  const std::vector<ep::Grasp> one{grasp(40, 0.9F)};
  const auto n = app::select_grasp(one, 0ms, {}, [nan](const ep::Grasp&) -> std::optional<double> {
    return static_cast<double>(nan);
  });
  EXPECT_FALSE(n.index);
  EXPECT_EQ(n.refusal, app::Refusal::kNotFinite);
}

TEST(GraspSelector, Select_LowScoresRefused) {
  app::SelectorLimits limits;
  limits.min_score = 0.5;
  const std::vector<ep::Grasp> gs{grasp(40, 0.49F), grasp(30, 0.1F)};
  const auto r = app::select_grasp(gs, 0ms, limits, kOneToOne);
  EXPECT_FALSE(r.index);
  EXPECT_EQ(r.refusal, app::Refusal::kLowScore);
}

TEST(GraspSelector, Select_NoGrasps) {
  EXPECT_EQ(app::select_grasp({}, 0ms, {}, kOneToOne).refusal, app::Refusal::kNoGrasps);
}
