#pragma once
// Pixels to millimetres: a grasp rectangle in image pixels -> the jaw opening in mm and a grasp
// pose in the robot base frame, by intersecting viewing rays with the table plane.
//
// A 2D rectangle says nothing about how tall the object is, so the plane the jaws close in is a
// choice of the caller: by default the table plane lifted by GraspOptions::grasp_height_mm (a
// configured height above the table, e.g. half the typical object height), or, when the caller
// has a depth value for the grasp centre (a depth camera), the plane parallel to the table
// through the centre's ray at that depth. The opening is measured in that plane; choosing it
// too low (at the table for a tall object) overstates the opening of a top-down view by the
// factor camera height / (camera height - object height).
#include <array>
#include <cstdint>
#include <optional>

#include <Eigen/Core>

#include "edgegrasp/edge_fw/calib/calibration.hpp"
#include "edgegrasp/edge_fw/result.hpp"

namespace edgegrasp::edge_fw::calib {

/// A grasp rectangle as the server returns it (protocol SPEC.md 5.4, hal/sim GraspRect): centre
/// (cx, cy) in pixels with the pixel-corner origin, x right, y down; width = gripper opening
/// along the direction (cos angle, sin angle) of the image axes, height = plate size across it;
/// angle in radians (any finite value; the server sends [-pi/2, pi/2)).
struct GraspPx {
  double cx = 0.0, cy = 0.0, width = 0.0, height = 0.0, angle = 0.0;
};

enum class ApproachAxis : std::uint8_t {
  kTableNormal,  ///< straight down onto the table: -table.normal (the usual top grasp)
  kAlongRay,     ///< along the centre's viewing ray, from the camera towards the table
};

struct GraspOptions {
  /// Size of the frame the grasp was found in; 0 x 0 means the calibration's own size. Any
  /// other size must be a resize of the calibrated image (the intrinsics are scaled to it).
  int image_width = 0;
  int image_height = 0;
  /// Height above the table (mm, >= 0) of the plane the jaws close in. Ignored with depth_mm.
  double grasp_height_mm = 0.0;
  /// When set (> 0, mm): depth of the grasp centre along the optical axis (camera-frame Z).
  /// A reading beyond the table gives a jaw plane below it (height_above_table_mm < 0): the
  /// pose is still returned; the arm controller keeps its own table clearance.
  std::optional<double> depth_mm;
  ApproachAxis approach = ApproachAxis::kTableNormal;
};

/// A grasp for the arm controller, base frame, mm and radians.
struct GraspPose {
  Eigen::Vector3d position_mm = Eigen::Vector3d::Zero();  ///< grasp centre (between the jaws)
  /// Unit direction the gripper moves in to reach the object (see ApproachAxis).
  Eigen::Vector3d approach = -Eigen::Vector3d::UnitZ();
  /// Unit closing direction, in the table plane, at yaw_rad (so with the sign the wrap chose).
  Eigen::Vector3d closing_axis = Eigen::Vector3d::UnitX();
  /// R_base_gripper: columns x = closing axis made orthogonal to the approach, z = approach,
  /// y = z cross x (right-handed).
  Eigen::Matrix3d orientation = Eigen::Matrix3d::Identity();
  /// Angle of the closing direction in the table plane from the base x axis projected onto the
  /// plane, counter-clockwise about the table normal, wrapped to [-pi/2, pi/2) because a
  /// parallel gripper turned by pi is the same grasp.
  double yaw_rad = 0.0;
  double opening_mm = 0.0;  ///< distance between the two jaw points
  double plate_mm = 0.0;    ///< the rectangle's height (plate size) at the same plane
  std::array<Eigen::Vector3d, 2> jaw_points_mm{};  ///< centre -/+ width/2 along the angle
  double height_above_table_mm = 0.0;              ///< of the plane the jaws were placed in
};

/// Wraps an angle into [-pi/2, pi/2).
double wrap_half_turn(double angle_rad);

/// The grasp in the base frame. Refuses (never a pose): non-finite grasp fields or options, a
/// negative width or height, a negative grasp height or non-positive depth (kInvalidArgument),
/// a ray parallel to the plane (kRayParallel), a plane behind the camera along a ray
/// (kBehindCamera), a pixel outside the lens model (kOutsideModel), an invalid calibration.
Result<GraspPose> to_grasp_pose(const GraspPx& grasp, const Calibration& calibration,
                                const GraspOptions& options = {});

}  // namespace edgegrasp::edge_fw::calib
