// The rectangle metric on hand-made geometry.
#include "edgegrasp/detect/rect_metric.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace det = edgegrasp::detect;

namespace {
constexpr float kDeg = static_cast<float>(std::numbers::pi / 180.0);
}

TEST(RectMetric, AngleDistance_WrapsAtHalfTurn) {
  EXPECT_NEAR(det::angle_distance(89 * kDeg, -89 * kDeg), 2 * kDeg, 1e-6);
  EXPECT_NEAR(det::angle_distance(10 * kDeg, 190 * kDeg), 0.0F, 1e-6);
  EXPECT_NEAR(det::angle_distance(0.0F, 90 * kDeg), 90 * kDeg, 1e-6);
}

TEST(RectMetric, Jaccard_OfKnownRectangles) {
  EXPECT_NEAR(det::rect_jaccard(0, 0, 10, 4, 0.3F, 0, 0, 10, 4, 0.3F), 1.0F, 1e-5);
  // Shifted by half the width along the opening: overlap 5x4 = 20, union 60.
  EXPECT_NEAR(det::rect_jaccard(0, 0, 10, 4, 0, 5, 0, 10, 4, 0), 20.0F / 60.0F, 1e-5);
  EXPECT_NEAR(det::rect_jaccard(0, 0, 10, 4, 0, 50, 0, 10, 4, 0), 0.0F, 1e-6);
  // Two 10x10 squares, one turned 45 degrees: the overlap is a regular octagon of area
  // 200 (sqrt 2 - 1) = 82.84 (not the axis-aligned boxes' 100).
  const float octagon = 200.0F * (std::sqrt(2.0F) - 1.0F);
  EXPECT_NEAR(det::rect_jaccard(0, 0, 10, 10, 0, 0, 0, 10, 10, 45 * kDeg),
              octagon / (200.0F - octagon), 1e-4);
  // A 180-degree turn is the same rectangle.
  EXPECT_NEAR(det::rect_jaccard(3, 4, 20, 6, 10 * kDeg, 3, 4, 20, 6, -170 * kDeg), 1.0F, 1e-5);
}

TEST(RectMetric, GraspCorrect_NeedsBothAngleAndJaccard) {
  const std::vector<det::GroundTruth> truth{{100, 100, 40, 12, 0.0F, 1}};
  det::Grasp g{100, 100, 40, 12, 29 * kDeg, 0.9F, 1};
  EXPECT_TRUE(det::grasp_correct(g, truth));
  g.angle = 31 * kDeg;  // Jaccard still high, angle off by more than 30 degrees
  EXPECT_FALSE(det::grasp_correct(g, truth));
  g.angle = 0.0F;
  g.cx = 130.0F;  // overlap 10x12 of union 70x12: Jaccard 1/7 < 0.25
  EXPECT_FALSE(det::grasp_correct(g, truth));
  g.cx = 110.0F;  // overlap 30x12 of 50x12: 0.6
  EXPECT_TRUE(det::grasp_correct(g, truth));
}

TEST(RectMetric, ImageTop1_JudgesOnlyTheBestScoringGrasp) {
  const std::vector<det::GroundTruth> truth{{50, 50, 30, 10, 0.0F, 1}};
  std::vector<det::Grasp> grasps{{50, 50, 30, 10, 0.0F, 0.4F, 1},
                                 {200, 200, 30, 10, 0.0F, 0.6F, 1}};
  EXPECT_FALSE(det::image_top1_correct(grasps, truth));
  grasps[0].score = 0.7F;
  EXPECT_TRUE(det::image_top1_correct(grasps, truth));
  EXPECT_FALSE(det::image_top1_correct({}, truth));
}

TEST(RectMetric, PerObject_ScoresEachObjectsBestNearbyGrasp) {
  // Objects 1 and 2; object 2's best grasp is wrong (90 degrees off), object 1's is right.
  const std::vector<det::GroundTruth> truth{
      {50, 50, 30, 10, 0.0F, 1}, {150, 50, 30, 10, 0.0F, 2}, {150, 55, 30, 10, 0.1F, 2}};
  const std::vector<det::Grasp> grasps{{52, 50, 30, 10, 0.0F, 0.5F, 1},
                                       {150, 50, 30, 10, 90 * kDeg, 0.9F, 1},
                                       {150, 52, 30, 10, 0.0F, 0.3F, 1}};
  const auto s = det::per_object_correct(grasps, truth);
  EXPECT_EQ(s.objects, 2);
  EXPECT_EQ(s.correct, 1);
}

TEST(RectMetric, ImageTopK_AnyOfTheKBestCounts) {
  const std::vector<det::GroundTruth> truth{{50, 50, 30, 10, 0.0F, 1}};
  const std::vector<det::Grasp> grasps{{200, 200, 30, 10, 0.0F, 0.9F, 1},
                                       {210, 10, 30, 10, 0.0F, 0.8F, 1},
                                       {50, 50, 30, 10, 0.0F, 0.7F, 1},
                                       {50, 50, 30, 10, 0.0F, 0.1F, 1}};
  EXPECT_FALSE(det::image_topk_correct(grasps, truth, 1));
  EXPECT_FALSE(det::image_topk_correct(grasps, truth, 2));
  EXPECT_TRUE(det::image_topk_correct(grasps, truth, 3));
  EXPECT_TRUE(det::image_topk_correct(grasps, truth, 5));  // k beyond the list: all of it
  EXPECT_FALSE(det::image_topk_correct({}, truth, 5));
}

// One ground truth, a 40 x 12 grasp at (100, 100), angle 0; each wrong best grasp is put where
// exactly one thing is off, and the breakdown names that thing.
TEST(RectMetric, ClassifyTop1_NamesWhatIsWrong) {
  using F = det::Failure;
  const std::vector<det::GroundTruth> truth{{100, 100, 40, 12, 0.0F, 1}};
  const auto one = [](det::Grasp g) { return std::vector<det::Grasp>{g}; };
  EXPECT_EQ(det::classify_top1({}, truth), F::kNoGrasp);
  EXPECT_EQ(det::classify_top1(one({100, 100, 40, 12, 0.1F, 0.9F, 1}), truth), F::kNone);
  // Far from the object (no mask: outside the grown rectangle).
  EXPECT_EQ(det::classify_top1(one({250, 40, 40, 12, 0.0F, 0.9F, 1}), truth), F::kBackground);
  // Right place and size, 60 degrees off.
  EXPECT_EQ(det::classify_top1(one({100, 100, 40, 12, 60 * kDeg, 0.9F, 1}), truth), F::kWrongAngle);
  // Right place and angle, a 12 px opening with 40 px plates: the size fails the overlap.
  EXPECT_EQ(det::classify_top1(one({100, 100, 12, 40, 0.0F, 0.9F, 1}), truth), F::kSize);
  // On the object (inside the grown rectangle), right angle and size, shifted along the plates
  // so the overlap is too small: the position is wrong.
  EXPECT_EQ(det::classify_top1(one({100, 109, 40, 12, 0.0F, 0.9F, 1}), truth), F::kWrongPosition);
  // With an instance mask, "on an object" is the mask's answer.
  const auto nothing_there = [](float, float) { return false; };
  EXPECT_EQ(det::classify_top1(one({100, 109, 40, 12, 0.0F, 0.9F, 1}), truth, nothing_there),
            F::kBackground);
  EXPECT_EQ(det::to_string(F::kSize), "size");
}
