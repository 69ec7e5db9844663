#include "edgegrasp/edge_fw/calib/grasp_pose.hpp"

#include <cmath>
#include <limits>
#include <numbers>

#include <gtest/gtest.h>

#include "calib_fixtures.hpp"

namespace edgegrasp::edge_fw::calib {
namespace {

using testing::look_at;
using testing::sim_topdown;
constexpr double kPi = std::numbers::pi;

// A 25-degree tilted camera with a little distortion, 560 mm from the table it looks at.
Calibration tilted_calibration() {
  Calibration c;
  c.intrinsics = testing::sim_intrinsics();
  c.intrinsics.distortion = {-0.08, 0.02, 0.0005, -0.0003, 0.0};
  c.table = TablePlane::at_height(40.0);
  const Eigen::Vector3d target(420, 30, 40);
  const Eigen::Vector3d eye =
      target + 560.0 * Eigen::Vector3d(-std::sin(25.0 * kPi / 180), 0, std::cos(25.0 * kPi / 180));
  c.T_base_camera = look_at(eye, target);
  return c;
}

// The grasp rectangle whose jaw endpoints image the two given base-frame points.
GraspPx grasp_between(const Calibration& c, const Eigen::Vector3d& p0, const Eigen::Vector3d& p1,
                      double height_px = 10.0) {
  const Eigen::Vector2d a = *base_to_pixel(c, p0);
  const Eigen::Vector2d b = *base_to_pixel(c, p1);
  const Eigen::Vector2d mid = 0.5 * (a + b);
  return {mid.x(), mid.y(), (b - a).norm(), height_px, std::atan2(b.y() - a.y(), b.x() - a.x())};
}

// Given the simulated top-down camera (600 mm, fx = 277 px), when a grasp 46.2 px wide lies at the
// image centre, then the opening is 46.2 * 600 / 277 = 100.0722 mm.
TEST(GraspPose, TopDownOpening_46p2PxAt600MmIs100p07Mm) {
  const int8::Result<GraspPose> pose = to_grasp_pose({160, 120, 46.2, 12, 0}, sim_topdown());
  ASSERT_TRUE(pose) << pose.error().describe();
  EXPECT_NEAR(pose->opening_mm, 46.2 * 600.0 / 277.0, 1e-9);
  EXPECT_NEAR(pose->opening_mm, 100.0722, 1e-4);
  EXPECT_NEAR(pose->plate_mm, 12.0 * 600.0 / 277.0, 1e-9);
  EXPECT_TRUE(pose->position_mm.isApprox(Eigen::Vector3d(400, 0, 0), 1e-12));
  EXPECT_TRUE(pose->approach.isApprox(-Eigen::Vector3d::UnitZ()));
  EXPECT_DOUBLE_EQ(pose->height_above_table_mm, 0.0);
}

// Image x is base -y in the simulated camera: angle 0 closes along base y (yaw -pi/2, which the
// wrap keeps), angle pi/2 (image down = base -x) closes along base x (yaw 0).
TEST(GraspPose, TopDownYaw_FollowsTheCameraMounting) {
  const int8::Result<GraspPose> along_u = to_grasp_pose({160, 120, 40, 10, 0}, sim_topdown());
  ASSERT_TRUE(along_u);
  EXPECT_NEAR(along_u->yaw_rad, -kPi / 2, 1e-12);
  const int8::Result<GraspPose> along_v =
      to_grasp_pose({160, 120, 40, 10, kPi / 2 - 1e-12}, sim_topdown());
  ASSERT_TRUE(along_v);
  EXPECT_NEAR(along_v->yaw_rad, 0.0, 1e-9);
  const int8::Result<GraspPose> diag = to_grasp_pose({160, 120, 40, 10, kPi / 4}, sim_topdown());
  ASSERT_TRUE(diag);
  // (cos, sin)(pi/4) in the image = base (-1, -1)/sqrt2, a turn of -3pi/4, wrapped to +pi/4.
  EXPECT_NEAR(diag->yaw_rad, kPi / 4, 1e-12);
  EXPECT_TRUE(diag->closing_axis.isApprox(Eigen::Vector3d(1, 1, 0).normalized(), 1e-12));
}

// Given a grasp height h, the jaws close in the plane h above the table: a top-down opening
// scales by (600 - h) / 600 and the position sits at z = h.
TEST(GraspPose, GraspHeight_LiftsThePlaneOfTheJaws) {
  GraspOptions options;
  options.grasp_height_mm = 90.0;
  const int8::Result<GraspPose> pose =
      to_grasp_pose({200, 100, 46.2, 12, 0.3}, sim_topdown(), options);
  ASSERT_TRUE(pose) << pose.error().describe();
  EXPECT_NEAR(pose->opening_mm, 46.2 * (600.0 - 90.0) / 277.0, 1e-9);
  EXPECT_NEAR(pose->position_mm.z(), 90.0, 1e-9);
  EXPECT_NEAR(pose->height_above_table_mm, 90.0, 1e-12);
}

// A depth along the optical axis replaces the grasp height: depth 450 mm on the top-down camera
// is 150 mm above the table.
TEST(GraspPose, DepthOption_PlacesTheJawsAtThatDepth) {
  GraspOptions options;
  options.depth_mm = 450.0;
  options.grasp_height_mm = 10.0;  // ignored
  const int8::Result<GraspPose> pose =
      to_grasp_pose({160, 120, 46.2, 12, 0}, sim_topdown(), options);
  ASSERT_TRUE(pose) << pose.error().describe();
  EXPECT_NEAR(pose->height_above_table_mm, 150.0, 1e-9);
  EXPECT_NEAR(pose->opening_mm, 46.2 * 450.0 / 277.0, 1e-9);
}

// Given a camera tilted 25 degrees (with lens distortion) and two jaw points 80 mm apart at 30 mm
// above the table with a known yaw, when their image rectangle is converted, then the opening,
// the yaw and the jaw points come back.
TEST(GraspPose, TiltedCamera_RecoversOpeningYawAndPosition) {
  const Calibration c = tilted_calibration();
  GraspOptions options;
  options.grasp_height_mm = 30.0;
  for (double yaw_deg : {-80.0, -35.0, 0.0, 20.0, 65.0}) {
    const double yaw = yaw_deg * kPi / 180;
    const Eigen::Vector3d centre(440, 10, 70);
    const Eigen::Vector3d half = 40.0 * Eigen::Vector3d(std::cos(yaw), std::sin(yaw), 0);
    const Eigen::Vector3d p0 = centre - half;
    const Eigen::Vector3d p1 = centre + half;
    const GraspPx g = grasp_between(c, p0, p1);
    const int8::Result<GraspPose> pose = to_grasp_pose(g, c, options);
    ASSERT_TRUE(pose) << pose.error().describe();
    EXPECT_NEAR(pose->opening_mm, 80.0, 1e-6) << yaw_deg;
    EXPECT_NEAR(pose->yaw_rad, yaw, 1e-9) << yaw_deg;
    EXPECT_LT((pose->position_mm - centre).norm(), 1e-6) << yaw_deg;
    EXPECT_LT((pose->jaw_points_mm[0] - p0).norm(), 1e-6);
    EXPECT_LT((pose->jaw_points_mm[1] - p1).norm(), 1e-6);
  }
}

// A grasp turned by pi (or any multiple) is the same grasp: the same yaw, opening and centre.
TEST(GraspPose, YawWrap_HalfTurnsGiveTheSameGrasp) {
  const Calibration c = tilted_calibration();
  const int8::Result<GraspPose> ref = to_grasp_pose({150, 130, 50, 10, 1.2}, c);
  ASSERT_TRUE(ref);
  for (double turn : {-2.0, -1.0, 1.0, 3.0}) {
    const int8::Result<GraspPose> p = to_grasp_pose({150, 130, 50, 10, 1.2 + turn * kPi}, c);
    ASSERT_TRUE(p);
    EXPECT_NEAR(p->yaw_rad, ref->yaw_rad, 1e-9) << turn;
    EXPECT_NEAR(p->opening_mm, ref->opening_mm, 1e-9);
    EXPECT_LT((p->position_mm - ref->position_mm).norm(), 1e-9);
    EXPECT_GE(p->yaw_rad, -kPi / 2);
    EXPECT_LT(p->yaw_rad, kPi / 2);
  }
}

TEST(GraspPose, WrapHalfTurn_MapsIntoMinusHalfPiToHalfPi) {
  EXPECT_DOUBLE_EQ(wrap_half_turn(0.0), 0.0);
  EXPECT_DOUBLE_EQ(wrap_half_turn(-kPi / 2), -kPi / 2);
  EXPECT_DOUBLE_EQ(wrap_half_turn(kPi / 2), -kPi / 2);
  EXPECT_NEAR(wrap_half_turn(100.0 * kPi / 180), -80.0 * kPi / 180, 1e-12);
  EXPECT_NEAR(wrap_half_turn(-100.0 * kPi / 180), 80.0 * kPi / 180, 1e-12);
  EXPECT_NEAR(wrap_half_turn(7.0 * kPi + 0.25), 0.25, 1e-9);
  for (double a = -20.0; a < 20.0; a += 0.01) {
    const double w = wrap_half_turn(a);
    EXPECT_GE(w, -kPi / 2);
    EXPECT_LT(w, kPi / 2);
    EXPECT_NEAR(std::remainder(a - w, kPi), 0.0, 1e-9);
  }
}

// Intrinsics stated at the 640x480 sensor, grasps from the 320x240 model input: the grasp gives
// the pose the 320x240 calibration gives, and the doubled grasp in the 640x480 frame too.
TEST(GraspPose, ResolutionScaling_640x480IntrinsicsFor320x240Grasps) {
  Calibration sensor = sim_topdown();
  sensor.intrinsics.image_width = 640;
  sensor.intrinsics.image_height = 480;
  sensor.intrinsics.fx = sensor.intrinsics.fy = 554.0;
  sensor.intrinsics.cx = 320.0;
  sensor.intrinsics.cy = 240.0;
  GraspOptions at_model;
  at_model.image_width = 320;
  at_model.image_height = 240;
  const GraspPx g{101.5, 77.25, 46.2, 12.0, 0.4};
  const int8::Result<GraspPose> scaled = to_grasp_pose(g, sensor, at_model);
  const int8::Result<GraspPose> native = to_grasp_pose(g, sim_topdown());
  const int8::Result<GraspPose> full =
      to_grasp_pose({2 * g.cx, 2 * g.cy, 2 * g.width, 24.0, g.angle}, sensor);
  ASSERT_TRUE(scaled && native && full);
  for (const GraspPose* p : {&*native, &*full}) {
    EXPECT_LT((scaled->position_mm - p->position_mm).norm(), 1e-9);
    EXPECT_NEAR(scaled->opening_mm, p->opening_mm, 1e-9);
    EXPECT_NEAR(scaled->yaw_rad, p->yaw_rad, 1e-12);
  }
  EXPECT_NEAR(scaled->opening_mm, 100.0722, 1e-4);
}

// The approach along the ray points from the camera to the grasp; the gripper frame stays a
// rotation whose x is the closing axis made orthogonal to the approach.
TEST(GraspPose, ApproachAlongRay_PointsFromTheCameraToTheGrasp) {
  const Calibration c = tilted_calibration();
  GraspOptions options;
  options.approach = ApproachAxis::kAlongRay;
  const int8::Result<GraspPose> p = to_grasp_pose({60, 200, 40, 10, -0.7}, c, options);
  ASSERT_TRUE(p) << p.error().describe();
  const Eigen::Vector3d to_grasp = (p->position_mm - c.T_base_camera.translation).normalized();
  EXPECT_GT(p->approach.dot(to_grasp), 0.9999);
  EXPECT_GT(p->approach.dot(-c.table.normal), 0.5);
  EXPECT_NEAR((p->orientation.transpose() * p->orientation - Eigen::Matrix3d::Identity()).norm(),
              0.0, 1e-12);
  EXPECT_NEAR(p->orientation.determinant(), 1.0, 1e-12);
  EXPECT_TRUE(p->orientation.col(2).isApprox(p->approach));
  EXPECT_GT(p->orientation.col(0).dot(p->closing_axis), 0.9);
}

// Given a camera looking at the horizon (optical axis parallel to the table), the centre row's
// rays never meet the table and the rows above it point away from it: both are refused.
TEST(GraspPose, Refuses_RayParallelToThePlaneAndPlaneBehindTheCamera) {
  Calibration c = sim_topdown();
  c.T_base_camera = look_at({0, 0, 300}, {1000, 0, 300}, -Eigen::Vector3d::UnitZ());
  const int8::Result<GraspPose> parallel = to_grasp_pose({160, 120, 20, 10, 0}, c);
  ASSERT_FALSE(parallel);
  EXPECT_EQ(parallel.error().code, int8::ErrorCode::kRayParallel);
  EXPECT_EQ(parallel.error().where, "grasp.centre");
  const int8::Result<GraspPose> away = to_grasp_pose({160, 60, 20, 10, 0}, c);
  ASSERT_FALSE(away);
  EXPECT_EQ(away.error().code, int8::ErrorCode::kBehindCamera);
  // Below the horizon the same camera is fine.
  EXPECT_TRUE(to_grasp_pose({160, 200, 20, 10, 0}, c));
  // A rectangle whose centre hits the table but one of whose jaws is above the horizon.
  const int8::Result<GraspPose> jaw = to_grasp_pose({160, 125, 40, 10, kPi / 2 - 0.01}, c);
  ASSERT_FALSE(jaw);
  EXPECT_EQ(jaw.error().where, "grasp.jaw[0]");
  // A grasp height above the camera puts the plane behind it even for a top-down camera.
  GraspOptions high;
  high.grasp_height_mm = 700.0;
  const int8::Result<GraspPose> above = to_grasp_pose({160, 120, 20, 10, 0}, sim_topdown(), high);
  ASSERT_FALSE(above);
  EXPECT_EQ(above.error().code, int8::ErrorCode::kBehindCamera);
}

TEST(GraspPose, Refuses_NonFiniteAndNegativeInputs) {
  const Calibration c = sim_topdown();
  constexpr double kNan = std::numeric_limits<double>::quiet_NaN();
  constexpr double kInf = std::numeric_limits<double>::infinity();
  const struct {
    GraspPx g;
    const char* field;
  } cases[] = {
      {{kNan, 120, 20, 10, 0}, "grasp.cx"},      {{160, kInf, 20, 10, 0}, "grasp.cy"},
      {{160, 120, kNan, 10, 0}, "grasp.width"},  {{160, 120, 20, -kInf, 0}, "grasp.height"},
      {{160, 120, 20, 10, kNan}, "grasp.angle"}, {{160, 120, -1, 10, 0}, "grasp.width"},
      {{160, 120, 20, -2, 0}, "grasp.height"}};
  for (const auto& t : cases) {
    const int8::Result<GraspPose> p = to_grasp_pose(t.g, c);
    ASSERT_FALSE(p) << t.field;
    EXPECT_EQ(p.error().code, int8::ErrorCode::kInvalidArgument) << t.field;
    EXPECT_EQ(p.error().where, t.field);
  }
  GraspOptions o;
  o.grasp_height_mm = kNan;
  EXPECT_EQ(to_grasp_pose({160, 120, 20, 10, 0}, c, o).error().where, "options.grasp_height_mm");
  o.grasp_height_mm = -5.0;
  EXPECT_EQ(to_grasp_pose({160, 120, 20, 10, 0}, c, o).error().where, "options.grasp_height_mm");
  o = {};
  o.depth_mm = 0.0;
  EXPECT_EQ(to_grasp_pose({160, 120, 20, 10, 0}, c, o).error().where, "options.depth_mm");
  o = {};
  o.image_width = 320;  // height left 0
  EXPECT_EQ(to_grasp_pose({160, 120, 20, 10, 0}, c, o).error().code,
            int8::ErrorCode::kInvalidArgument);
  Calibration bad = c;
  bad.intrinsics.fx = kNan;
  EXPECT_EQ(to_grasp_pose({160, 120, 20, 10, 0}, bad).error().where, "intrinsics.fx");
}

// A zero-width grasp is still a grasp: opening 0, the yaw from the angle.
TEST(GraspPose, ZeroWidth_GivesZeroOpeningAndTheYawOfTheAngle) {
  const int8::Result<GraspPose> p =
      to_grasp_pose({160, 120, 0.0, 0.0, kPi / 2 - 1e-9}, sim_topdown());
  ASSERT_TRUE(p);
  EXPECT_DOUBLE_EQ(p->opening_mm, 0.0);
  EXPECT_DOUBLE_EQ(p->plate_mm, 0.0);
  EXPECT_NEAR(p->yaw_rad, 0.0, 1e-6);
}

}  // namespace
}  // namespace edgegrasp::edge_fw::calib
