#include "edgegrasp/edge_fw/calib/calibration.hpp"

#include <cmath>

#include <Eigen/Dense>

#include "format.hpp"

namespace edgegrasp::edge_fw::calib {

using detail::num;

Result<void> validate(const Calibration& c) {
  if (auto valid = validate(c.intrinsics); !valid) return valid.error();
  const Eigen::Matrix3d& r = c.T_base_camera.rotation;
  if (!r.allFinite()) {
    return Error{ErrorCode::kBadField, "T_base_camera.rotation", "must be finite"};
  }
  if (orthonormality_error(r) > 1e-6) {
    return Error{
        ErrorCode::kBadField, "T_base_camera.rotation",
        "not orthonormal (max |R^T R - I| = " + num(orthonormality_error(r)) + ", allowed 1e-6)"};
  }
  if (r.determinant() < 0.0) {
    return Error{ErrorCode::kBadField, "T_base_camera.rotation",
                 "a reflection (det = " + num(r.determinant()) + "), not a rotation"};
  }
  if (!c.T_base_camera.translation.allFinite()) {
    return Error{ErrorCode::kBadField, "T_base_camera.translation_mm", "must be finite"};
  }
  if (!c.table.normal.allFinite() || std::abs(c.table.normal.norm() - 1.0) > 1e-6) {
    return Error{ErrorCode::kBadField, "table.normal",
                 "must be a unit vector (length " + num(c.table.normal.norm()) + ")"};
  }
  if (!std::isfinite(c.table.offset_mm)) {
    return Error{ErrorCode::kBadField, "table.offset_mm", "must be finite"};
  }
  const double camera_height = c.table.height_of(c.T_base_camera.translation);
  if (!(camera_height > 0.0)) {
    return Error{ErrorCode::kBadField, "table",
                 "the camera is " + num(camera_height) +
                     " mm above the table: it must be above it (the normal points up, "
                     "towards the camera)"};
  }
  return {};
}

Result<Calibration> at_resolution(const Calibration& c, int width, int height) {
  Result<Intrinsics> k = scaled_to(c.intrinsics, width, height);
  if (!k) return k.error();
  Calibration out = c;
  out.intrinsics = *k;
  return out;
}

Result<Ray> pixel_ray(const Calibration& c, const Eigen::Vector2d& pixel) {
  Result<Eigen::Vector2d> n = undistort(c.intrinsics, pixel);
  if (!n) return n.error();
  const Eigen::Vector3d in_camera(n->x(), n->y(), 1.0);
  return Ray{c.T_base_camera.translation, c.T_base_camera.rotation * in_camera};
}

Result<Eigen::Vector3d> pixel_to_table(const Calibration& c, const Eigen::Vector2d& pixel,
                                       double height_mm) {
  Result<Ray> ray = pixel_ray(c, pixel);
  if (!ray) return ray.error();
  return intersect(*ray, c.table, height_mm);
}

Result<Eigen::Vector2d> base_to_pixel(const Calibration& c, const Eigen::Vector3d& p_base) {
  const Eigen::Vector3d p = c.T_base_camera.inverse().apply(p_base);
  if (!p.allFinite()) return Error{ErrorCode::kInvalidArgument, "point", "must be finite"};
  if (!(p.z() > 0.0)) {
    return Error{ErrorCode::kBehindCamera, "point",
                 "not in front of the camera (camera Z = " + num(p.z()) + " mm)"};
  }
  return project(c.intrinsics, p);
}

}  // namespace edgegrasp::edge_fw::calib
