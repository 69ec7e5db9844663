#include "edgegrasp/edge_fw/calib/table_fit.hpp"

#include <cmath>
#include <numbers>
#include <vector>

#include <gtest/gtest.h>

#include "calib_fixtures.hpp"

namespace edgegrasp::edge_fw::calib {
namespace {

using testing::Gaussian;
using testing::look_at;
constexpr double kDeg = std::numbers::pi / 180.0;

// T_table_camera of a camera 560 mm from the table point it looks at, tilted 25 degrees.
RigidTransform tilted_pose() {
  const Eigen::Vector3d target(420, 20, 0);
  const Eigen::Vector3d eye =
      target + 560.0 * Eigen::Vector3d(-std::sin(25 * kDeg) * std::cos(20 * kDeg),
                                       -std::sin(25 * kDeg) * std::sin(20 * kDeg),
                                       std::cos(25 * kDeg));
  return look_at(eye, target);
}

// The visible points of an nx x ny grid over the table, with Gaussian pixel noise sigma.
std::vector<PointCorrespondence> grid_points(const Intrinsics& k, const RigidTransform& t_table_cam,
                                             int nx, int ny, double sigma, std::uint64_t seed) {
  Calibration c;
  c.intrinsics = k;
  c.T_base_camera = t_table_cam;
  Gaussian noise(seed);
  std::vector<PointCorrespondence> pts;
  for (int i = 0; i < nx; ++i) {
    for (int j = 0; j < ny; ++j) {
      const Eigen::Vector2d xy(200.0 + 460.0 * i / (nx - 1), -240.0 + 520.0 * j / (ny - 1));
      const int8::Result<Eigen::Vector2d> px = base_to_pixel(c, {xy.x(), xy.y(), 0.0});
      if (!px || px->x() < 4 || px->x() > k.image_width - 4 || px->y() < 4 ||
          px->y() > k.image_height - 4) {
        continue;
      }
      const double du = sigma * noise();
      const double dv = sigma * noise();
      pts.push_back({*px + Eigen::Vector2d(du, dv), xy});
    }
  }
  return pts;
}

TEST(TableFit, ExactPoints_RecoverThePoseToRounding) {
  Intrinsics k = testing::sim_intrinsics();
  k.distortion = {-0.09, 0.02, 0.0006, -0.0004, 0.0};
  const RigidTransform truth = tilted_pose();
  const auto pts = grid_points(k, truth, 6, 5, 0.0, 1);
  ASSERT_GE(pts.size(), 20U);
  const int8::Result<FitResult> fit = fit_table_extrinsic(k, pts);
  ASSERT_TRUE(fit) << fit.error().describe();
  EXPECT_LT((fit->T_table_camera.translation - truth.translation).norm(), 1e-6);
  EXPECT_LT(testing::rotation_angle(fit->T_table_camera.rotation, truth.rotation), 1e-9);
  EXPECT_LT(fit->rms_px, 1e-6);
  EXPECT_EQ(fit->residuals_px.size(), pts.size());
}

// Given 0.5 px noise on the ~40 visible points of an 8 x 6 grid seen 25 degrees tilted from
// 560 mm, the pose comes back within the noise's spread: over 40 seeds the RMS errors were
// 2.1 mm (position; the sideways shift trades off against the tilt) and 0.20 degrees, and the
// pixel that sees a table point moved by 0.13 px RMS at the image centre and 0.42 px at the
// corners (extrapolated beyond the grid). The bounds are ~2.5 times those; the RMS residual
// sits near its expectation sigma sqrt(2 (1 - 6 / 2N)) = 0.67 px.
TEST(TableFit, NoisyPoints_RecoverThePoseAndReportAPlausibleRms) {
  const Intrinsics k = testing::sim_intrinsics();
  const RigidTransform truth = tilted_pose();
  for (std::uint64_t seed : {11U, 12U, 13U, 14U, 15U}) {
    const auto pts = grid_points(k, truth, 8, 6, 0.5, seed);
    ASSERT_GE(pts.size(), 30U);
    const int8::Result<FitResult> fit = fit_table_extrinsic(k, pts);
    ASSERT_TRUE(fit) << fit.error().describe();
    const double dt = (fit->T_table_camera.translation - truth.translation).norm();
    const double dr = testing::rotation_angle(fit->T_table_camera.rotation, truth.rotation);
    EXPECT_LT(dt, 5.0) << seed;
    EXPECT_LT(dr, 0.5 * kDeg) << seed;
    EXPECT_GT(fit->rms_px, 0.5) << seed;
    EXPECT_LT(fit->rms_px, 0.85) << seed;
    EXPECT_LE(fit->rms_px, fit->initial_rms_px);
    EXPECT_LT(fit->max_px, 5 * 0.5 * std::sqrt(2.0)) << seed;
    // What the arm needs: the table point each pixel sees, measured as the pixel at which the
    // fitted calibration sees the true point (millimetres per pixel vary over a tilted view).
    Calibration fitted = calibration_from_fit(k, *fit), real;
    real.intrinsics = k;
    real.T_base_camera = truth;
    const auto moved = [&](double u, double v) {
      return (*base_to_pixel(fitted, *pixel_to_table(real, {u, v})) - Eigen::Vector2d(u, v)).norm();
    };
    EXPECT_LT(moved(160, 120), 0.35) << seed;
    EXPECT_LT(moved(5, 5), 1.1) << seed;
    EXPECT_LT(moved(315, 5), 1.1) << seed;
    EXPECT_LT(moved(5, 235), 1.1) << seed;
    EXPECT_LT(moved(315, 235), 1.1) << seed;
  }
}

TEST(TableFit, TableHeight_RaisesTheCalibration) {
  const Intrinsics k = testing::sim_intrinsics();
  const RigidTransform truth = tilted_pose();
  const int8::Result<FitResult> fit = fit_table_extrinsic(k, grid_points(k, truth, 5, 4, 0.0, 1));
  ASSERT_TRUE(fit);
  const Calibration c = calibration_from_fit(k, *fit, 75.0);
  EXPECT_TRUE(validate(c).ok());
  EXPECT_NEAR(c.T_base_camera.translation.z(), truth.translation.z() + 75.0, 1e-6);
  EXPECT_DOUBLE_EQ(c.table.offset_mm, 75.0);
  ASSERT_TRUE(c.fit);
  EXPECT_EQ(c.fit->points, fit->residuals_px.size());
}

// Four points in general position determine the pose.
TEST(TableFit, FourPoints_AreEnough) {
  const Intrinsics k = testing::sim_intrinsics();
  Calibration c;
  c.intrinsics = k;
  c.T_base_camera = tilted_pose();
  std::vector<PointCorrespondence> pts;
  for (const Eigen::Vector2d& xy : {Eigen::Vector2d(330, -60), Eigen::Vector2d(500, -40),
                                    Eigen::Vector2d(480, 120), Eigen::Vector2d(350, 90)}) {
    pts.push_back({*base_to_pixel(c, {xy.x(), xy.y(), 0}), xy});
  }
  const int8::Result<FitResult> fit = fit_table_extrinsic(k, pts);
  ASSERT_TRUE(fit) << fit.error().describe();
  EXPECT_LT((fit->T_table_camera.translation - c.T_base_camera.translation).norm(), 1e-6);
}

TEST(TableFit, Refuses_DegenerateInput) {
  const Intrinsics k = testing::sim_intrinsics();
  const RigidTransform truth = tilted_pose();
  const auto good = grid_points(k, truth, 5, 4, 0.0, 1);
  Calibration c;
  c.intrinsics = k;
  c.T_base_camera = truth;
  auto at = [&](double x, double y) {
    return PointCorrespondence{*base_to_pixel(c, {x, y, 0}), {x, y}};
  };

  // Fewer than 4.
  const std::vector<PointCorrespondence> three(good.begin(), good.begin() + 3);
  EXPECT_EQ(fit_table_extrinsic(k, three).error().code, int8::ErrorCode::kTooFewPoints);
  EXPECT_EQ(fit_table_extrinsic(k, {}).error().code, int8::ErrorCode::kTooFewPoints);

  // A duplicate table position (even with a different pixel) and a duplicate pixel.
  auto dup = good;
  dup.push_back({good[2].pixel + Eigen::Vector2d(3, 0), good[2].table_mm});
  const int8::Result<FitResult> d = fit_table_extrinsic(k, dup);
  ASSERT_FALSE(d);
  EXPECT_EQ(d.error().code, int8::ErrorCode::kDegenerate);
  EXPECT_NE(d.error().message.find("duplicates"), std::string::npos) << d.error().message;
  auto dup_px = good;
  dup_px.push_back({good[4].pixel, good[4].table_mm + Eigen::Vector2d(10, 0)});
  EXPECT_EQ(fit_table_extrinsic(k, dup_px).error().code, int8::ErrorCode::kDegenerate);

  // All collinear on the table.
  std::vector<PointCorrespondence> line;
  for (int i = 0; i < 8; ++i) line.push_back(at(300 + 30 * i, -50 + 10 * i));
  const int8::Result<FitResult> l = fit_table_extrinsic(k, line);
  ASSERT_FALSE(l);
  EXPECT_EQ(l.error().code, int8::ErrorCode::kDegenerate);
  EXPECT_NE(l.error().message.find("collinear"), std::string::npos);

  // Four points, three of them on a line.
  const std::vector<PointCorrespondence> three_on_a_line = {at(320, -40), at(400, 0), at(480, 40),
                                                            at(420, 120)};
  const int8::Result<FitResult> t = fit_table_extrinsic(k, three_on_a_line);
  ASSERT_FALSE(t);
  EXPECT_EQ(t.error().code, int8::ErrorCode::kDegenerate);

  // Non-finite values.
  auto nan = good;
  nan[1].pixel.x() = std::nan("");
  EXPECT_EQ(fit_table_extrinsic(k, nan).error().where, "points[1]");

  // Invalid intrinsics.
  Intrinsics bad = k;
  bad.fx = -1;
  EXPECT_EQ(fit_table_extrinsic(bad, good).error().where, "intrinsics.fx");
}

// Table axes given left-handed seen from above (x, y swapped) put the camera under the table.
TEST(TableFit, Refuses_LeftHandedTableAxes) {
  const Intrinsics k = testing::sim_intrinsics();
  auto pts = grid_points(k, tilted_pose(), 5, 4, 0.0, 1);
  for (auto& p : pts) std::swap(p.table_mm.x(), p.table_mm.y());
  const int8::Result<FitResult> fit = fit_table_extrinsic(k, pts);
  ASSERT_FALSE(fit);
  EXPECT_EQ(fit.error().code, int8::ErrorCode::kInvalidArgument);
  EXPECT_NE(fit.error().message.find("left-handed"), std::string::npos) << fit.error().message;
}

}  // namespace
}  // namespace edgegrasp::edge_fw::calib
