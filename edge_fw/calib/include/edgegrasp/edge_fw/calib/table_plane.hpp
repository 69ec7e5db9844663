#pragma once
// The table plane in the robot base frame and the viewing ray that meets it.
#include <Eigen/Core>

#include "edgegrasp/edge_fw/result.hpp"

namespace edgegrasp::edge_fw::calib {

/// Points p on the table satisfy normal . p = offset_mm. normal is a unit vector pointing up, out
/// of the table towards the camera. The default is the base frame's z = 0; a table at height H
/// is {(0, 0, 1), H}.
struct TablePlane {
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
  double offset_mm = 0.0;

  static TablePlane at_height(double table_height_mm) {
    return {Eigen::Vector3d::UnitZ(), table_height_mm};
  }
  /// Signed height of p above the plane (mm, positive on the normal's side).
  double height_of(const Eigen::Vector3d& p) const { return normal.dot(p) - offset_mm; }
};

/// A viewing ray in the base frame: origin + s * direction for s > 0. direction is not unit:
/// it is R (x, y, 1) for normalised image coordinates (x, y), so s is the depth along the
/// optical axis (the camera-frame Z) in mm.
struct Ray {
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();
  Eigen::Vector3d direction = Eigen::Vector3d::UnitZ();
};

/// Where the ray meets the plane lifted by lift_mm along its normal (normal . p = offset + lift).
/// kRayParallel when |normal . direction| / |direction| (the sine of the ray's angle to the
/// plane) is below 1e-9, kBehindCamera when the plane is behind the origin along the ray (s <= 0:
/// the ray points away from it), kInvalidArgument on non-finite input.
Result<Eigen::Vector3d> intersect(const Ray& ray, const TablePlane& plane, double lift_mm = 0.0);

}  // namespace edgegrasp::edge_fw::calib
