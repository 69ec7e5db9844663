#include "edgegrasp/sim/geometry.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace s = edgegrasp::sim;

TEST(SceneGeometry, ConvexHull_DropsInteriorPointsAndIsPositive) {
  const auto hull = s::convex_hull({{0, 0}, {4, 0}, {4, 4}, {0, 4}, {2, 2}, {1, 3}});
  EXPECT_EQ(hull.size(), 4U);
  EXPECT_DOUBLE_EQ(s::signed_area(hull), 16.0);
}

TEST(SceneGeometry, Contains_InsideOutsideOfRotatedRect) {
  const auto poly = s::to_polygon(s::rotated_rect({10, 10}, 20, 4, std::numbers::pi / 4));
  EXPECT_TRUE(s::contains(poly, {10, 10}));
  EXPECT_TRUE(s::contains(poly, {15, 15}));  // along the long axis
  EXPECT_FALSE(s::contains(poly, {15, 5}));  // across it, beyond 2 px
}

TEST(SceneGeometry, SignedDistance_NegativeInsidePositiveOutside) {
  const auto sq = s::to_polygon(s::rotated_rect({0, 0}, 10, 10, 0.0));
  EXPECT_NEAR(s::signed_distance(sq, {0, 0}), -5.0, 1e-12);
  EXPECT_NEAR(s::signed_distance(sq, {8, 0}), 3.0, 1e-12);
  EXPECT_NEAR(s::signed_distance(sq, {8, 9}), 5.0, 1e-12);  // nearest point is the corner (5, 5)
}

TEST(SceneGeometry, Intersects_SeparatedTouchingAndCrossing) {
  const auto a = s::to_polygon(s::rotated_rect({0, 0}, 10, 10, 0.0));
  EXPECT_FALSE(s::intersects(a, s::to_polygon(s::rotated_rect({20, 0}, 10, 10, 0.3))));
  EXPECT_TRUE(s::intersects(a, s::to_polygon(s::rotated_rect({9, 0}, 10, 2, 0.0))));
  // A thin diagonal bar crossing the square's corner region without containing a vertex of it.
  EXPECT_TRUE(
      s::intersects(a, s::to_polygon(s::rotated_rect({5, 5}, 30, 1, -std::numbers::pi / 4))));
  EXPECT_FALSE(
      s::intersects(a, s::to_polygon(s::rotated_rect({9, 9}, 30, 1, -std::numbers::pi / 4))));
}

TEST(SceneGeometry, ClipLine_ReportsEntryExitAndNormals) {
  const auto sq = s::to_polygon(s::rotated_rect({0, 0}, 10, 10, 0.0));
  const auto chord = s::clip_line(sq, {-20, 1}, {1, 0});
  ASSERT_TRUE(chord.has_value());
  EXPECT_NEAR(chord->t_in, 15.0, 1e-12);
  EXPECT_NEAR(chord->t_out, 25.0, 1e-12);
  EXPECT_NEAR(chord->normal_in.x, -1.0, 1e-12);
  EXPECT_NEAR(chord->normal_out.x, 1.0, 1e-12);
  EXPECT_FALSE(s::clip_line(sq, {-20, 6}, {1, 0}).has_value());
}
