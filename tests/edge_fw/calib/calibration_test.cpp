#include "edgegrasp/edge_fw/calib/calibration.hpp"

#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

#include "calib_fixtures.hpp"

namespace edgegrasp::edge_fw::calib {
namespace {

Calibration tilted() {
  Calibration c;
  c.intrinsics = testing::sim_intrinsics();
  c.intrinsics.distortion = {-0.1, 0.03, 0.0008, 0.0004, 0.0};
  c.table = TablePlane::at_height(25.0);
  c.T_base_camera = testing::look_at({150, -90, 620}, {430, 40, 25});
  return c;
}

// Pixel -> table point -> pixel, over the whole image and at several heights above the table.
TEST(Calibration, PixelToTableThenBaseToPixel_RoundTrips) {
  const Calibration c = tilted();
  for (double height : {0.0, 45.0, 200.0}) {
    for (double v = 0.0; v <= 240.0; v += 20.0) {
      for (double u = 0.0; u <= 320.0; u += 20.0) {
        const int8::Result<Eigen::Vector3d> p = pixel_to_table(c, {u, v}, height);
        ASSERT_TRUE(p) << p.error().describe();
        EXPECT_NEAR(c.table.height_of(*p), height, 1e-9);
        const int8::Result<Eigen::Vector2d> back = base_to_pixel(c, *p);
        ASSERT_TRUE(back);
        EXPECT_NEAR((*back - Eigen::Vector2d(u, v)).norm(), 0.0, 1e-8) << u << "," << v;
      }
    }
  }
}

// Table point -> pixel -> table point, for the simulated top-down camera: exact pinhole numbers.
TEST(Calibration, BaseToPixelThenPixelToTable_TopDownNumbers) {
  const Calibration c = testing::sim_topdown();
  const int8::Result<Eigen::Vector2d> px = base_to_pixel(c, {400.0 + 60.0, 30.0, 0.0});
  ASSERT_TRUE(px);
  // base +x is image up, base +y image left: 600 mm away, 1 mm = 277 / 600 px.
  EXPECT_NEAR(px->x(), 160.0 - 30.0 * 277.0 / 600.0, 1e-12);
  EXPECT_NEAR(px->y(), 120.0 - 60.0 * 277.0 / 600.0, 1e-12);
  const int8::Result<Eigen::Vector3d> p = pixel_to_table(c, *px);
  ASSERT_TRUE(p);
  EXPECT_TRUE(p->isApprox(Eigen::Vector3d(460, 30, 0), 1e-12));
  const int8::Result<Eigen::Vector2d> behind = base_to_pixel(c, {400, 0, 700});
  ASSERT_FALSE(behind);
  EXPECT_EQ(behind.error().code, int8::ErrorCode::kBehindCamera);
}

TEST(Calibration, PixelRay_DepthParameterIsTheCameraZ) {
  const Calibration c = tilted();
  const int8::Result<Ray> ray = pixel_ray(c, {37.0, 201.0});
  ASSERT_TRUE(ray);
  const Eigen::Vector3d at_500 = ray->origin + 500.0 * ray->direction;
  EXPECT_NEAR(c.T_base_camera.inverse().apply(at_500).z(), 500.0, 1e-9);
}

TEST(Calibration, Validate_RefusesBadPosesAndPlanes) {
  EXPECT_TRUE(validate(tilted()).ok());
  Calibration c = tilted();
  c.T_base_camera.rotation(0, 0) += 1e-3;
  EXPECT_EQ(validate(c).error().where, "T_base_camera.rotation");
  c = tilted();
  c.T_base_camera.rotation.col(0) *= -1.0;  // a reflection
  EXPECT_EQ(validate(c).error().where, "T_base_camera.rotation");
  c = tilted();
  c.table.normal = Eigen::Vector3d(0, 0, 2);
  EXPECT_EQ(validate(c).error().where, "table.normal");
  c = tilted();
  c.table = TablePlane::at_height(700.0);  // above the camera
  EXPECT_EQ(validate(c).error().where, "table");
  c = tilted();
  c.table.normal = -c.table.normal;  // pointing down, away from the camera
  c.table.offset_mm = -c.table.offset_mm;
  EXPECT_EQ(validate(c).error().where, "table");
}

TEST(Calibration, AtResolution_ScalesOnlyTheIntrinsics) {
  const Calibration c = tilted();
  const int8::Result<Calibration> big = at_resolution(c, 640, 480);
  ASSERT_TRUE(big);
  EXPECT_DOUBLE_EQ(big->intrinsics.fx, 554.0);
  EXPECT_TRUE(big->T_base_camera.rotation == c.T_base_camera.rotation);
  const Eigen::Vector3d a = *pixel_to_table(c, {10.25, 200.5});
  const Eigen::Vector3d b = *pixel_to_table(*big, {20.5, 401.0});
  EXPECT_NEAR((a - b).norm(), 0.0, 1e-9);
}

TEST(Intersect, ParallelAndBehindRaysAreRefused) {
  const TablePlane table;
  const Ray level{{0, 0, 100}, {1, 0, 0}};
  EXPECT_EQ(intersect(level, table).error().code, int8::ErrorCode::kRayParallel);
  const Ray up{{0, 0, 100}, {0.3, 0, 1}};
  EXPECT_EQ(intersect(up, table).error().code, int8::ErrorCode::kBehindCamera);
  const Ray down{{0, 0, 100}, {0.5, 0, -1}};
  const int8::Result<Eigen::Vector3d> hit = intersect(down, table, 20.0);
  ASSERT_TRUE(hit);
  EXPECT_TRUE(hit->isApprox(Eigen::Vector3d(40, 0, 20)));
  const Ray nan{{0, 0, std::nan("")}, {0, 0, -1}};
  EXPECT_EQ(intersect(nan, table).error().code, int8::ErrorCode::kInvalidArgument);
}

}  // namespace
}  // namespace edgegrasp::edge_fw::calib
