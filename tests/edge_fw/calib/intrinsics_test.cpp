#include "edgegrasp/edge_fw/calib/intrinsics.hpp"

#include <cmath>
#include <limits>

#include <gtest/gtest.h>

#include "calib_fixtures.hpp"

namespace edgegrasp::edge_fw::calib {
namespace {

Intrinsics distorted() {
  Intrinsics k = testing::sim_intrinsics();
  k.distortion = {-0.12, 0.05, 0.001, -0.0007, -0.01};
  return k;
}

// Every pixel of the image (and its corners) undistorts to a ray that projects back onto it.
TEST(Intrinsics, UndistortThenProject_RoundTripsEveryPixel) {
  for (const Intrinsics& k : {testing::sim_intrinsics(), distorted()}) {
    for (double v = 0.0; v <= 240.0; v += 7.5) {
      for (double u = 0.0; u <= 320.0; u += 8.0) {
        const int8::Result<Eigen::Vector2d> n = undistort(k, {u, v});
        ASSERT_TRUE(n) << u << "," << v << ": " << n.error().describe();
        for (double depth : {1.0, 600.0}) {
          const Eigen::Vector2d back = project(k, depth * Eigen::Vector3d(n->x(), n->y(), 1.0));
          EXPECT_NEAR(back.x(), u, 1e-8);
          EXPECT_NEAR(back.y(), v, 1e-8);
        }
      }
    }
  }
}

TEST(Intrinsics, ProjectThenUndistort_RoundTripsCameraPoints) {
  const Intrinsics k = distorted();
  const Eigen::Vector3d p(-120.0, 75.0, 480.0);
  const Eigen::Vector2d px = project(k, p);
  const int8::Result<Eigen::Vector2d> n = undistort(k, px);
  ASSERT_TRUE(n);
  EXPECT_NEAR(n->x(), p.x() / p.z(), 1e-12);
  EXPECT_NEAR(n->y(), p.y() / p.z(), 1e-12);
}

// Far outside the image a strong barrel model folds back on itself: no unique inverse, refused.
TEST(Intrinsics, Undistort_RefusesPixelsWhereTheModelFolds) {
  Intrinsics k = testing::sim_intrinsics();
  k.distortion.k1 = -0.4;  // r_d = r (1 - 0.4 r^2) peaks at r = 0.91, r_d = 0.61 (169 px)
  EXPECT_TRUE(undistort(k, {160.0 + 150.0, 120.0}));
  const int8::Result<Eigen::Vector2d> n = undistort(k, {160.0 + 200.0, 120.0});
  ASSERT_FALSE(n);
  EXPECT_EQ(n.error().code, int8::ErrorCode::kOutsideModel);
  EXPECT_FALSE(undistort(k, {std::numeric_limits<double>::quiet_NaN(), 0.0}));
}

TEST(Intrinsics, ScaledTo_HalfResolutionHalvesFocalAndPrincipalPoint) {
  Intrinsics k = distorted();
  k.image_width = 640;
  k.image_height = 480;
  k.fx = 554.0;
  k.fy = 556.0;
  k.cx = 322.0;
  k.cy = 236.0;
  const int8::Result<Intrinsics> half = scaled_to(k, 320, 240);
  ASSERT_TRUE(half);
  EXPECT_DOUBLE_EQ(half->fx, 277.0);
  EXPECT_DOUBLE_EQ(half->fy, 278.0);
  EXPECT_DOUBLE_EQ(half->cx, 161.0);  // pixel-corner origin: no 0.5 shift
  EXPECT_DOUBLE_EQ(half->cy, 118.0);
  EXPECT_EQ(half->image_width, 320);
  EXPECT_EQ(half->distortion.k1, k.distortion.k1);
  EXPECT_FALSE(scaled_to(k, 0, 240));
}

// The convention, pixel by pixel: pixel (i, j) of the 320x240 frame is the 2x2 block (2i..2i+1,
// 2j..2j+1) of the 640x480 sensor. Its centre (i + 0.5, j + 0.5) and its corner (i, j) see the
// rays of (2i + 1, 2j + 1) and (2i, 2j) in the sensor image.
TEST(Intrinsics, ScaledTo_PixelCentresAtHalfIntegersMatchAcrossResolutions) {
  Intrinsics sensor = distorted();
  sensor.image_width = 640;
  sensor.image_height = 480;
  sensor.fx = sensor.fy = 554.0;
  sensor.cx = 320.0;
  sensor.cy = 240.0;
  const Intrinsics model = *scaled_to(sensor, 320, 240);
  for (int j : {0, 17, 119, 239}) {
    for (int i : {0, 40, 160, 319}) {
      const Eigen::Vector2d centre = *undistort(model, {i + 0.5, j + 0.5});
      const Eigen::Vector2d block_centre = *undistort(sensor, {2.0 * i + 1.0, 2.0 * j + 1.0});
      EXPECT_NEAR((centre - block_centre).norm(), 0.0, 1e-12) << i << "," << j;
      const Eigen::Vector2d corner = *undistort(model, {1.0 * i, 1.0 * j});
      const Eigen::Vector2d block_corner = *undistort(sensor, {2.0 * i, 2.0 * j});
      EXPECT_NEAR((corner - block_corner).norm(), 0.0, 1e-12) << i << "," << j;
    }
  }
  // The image centre is the principal point at both sizes (a centred lens).
  EXPECT_NEAR(undistort(model, {160.0, 120.0})->norm(), 0.0, 1e-15);
}

TEST(Intrinsics, Validate_NamesTheFieldOutOfRange) {
  const struct {
    void (*edit)(Intrinsics&);
    const char* field;
  } cases[] = {
      {[](Intrinsics& k) { k.image_width = 0; }, "intrinsics.image_width"},
      {[](Intrinsics& k) { k.image_height = -1; }, "intrinsics.image_height"},
      {[](Intrinsics& k) { k.fx = 0.0; }, "intrinsics.fx"},
      {[](Intrinsics& k) { k.fy = -277.0; }, "intrinsics.fy"},
      {[](Intrinsics& k) { k.cx = 320.0; }, "intrinsics.cx"},
      {[](Intrinsics& k) { k.cy = std::numeric_limits<double>::infinity(); }, "intrinsics.cy"},
      {[](Intrinsics& k) { k.distortion.p2 = std::numeric_limits<double>::quiet_NaN(); },
       "intrinsics.distortion.p2"},
  };
  EXPECT_TRUE(validate(testing::sim_intrinsics()).ok());
  for (const auto& c : cases) {
    Intrinsics k = testing::sim_intrinsics();
    c.edit(k);
    const Error e = validate(k).error();
    EXPECT_EQ(e.code, int8::ErrorCode::kBadField) << c.field;
    EXPECT_EQ(e.where, c.field);
  }
}

}  // namespace
}  // namespace edgegrasp::edge_fw::calib
