#pragma once
// The whole camera/table calibration: intrinsics, the camera pose in the robot base frame and
// the table plane in the base frame. Base frame: the robot's, in mm (REP-103 style: x forward,
// y left, z up is the expected orientation, but nothing here depends on it except the default
// table normal +z).
#include <cstddef>
#include <optional>
#include <string>

#include <Eigen/Core>

#include "edgegrasp/edge_fw/calib/intrinsics.hpp"
#include "edgegrasp/edge_fw/calib/rigid_transform.hpp"
#include "edgegrasp/edge_fw/calib/table_plane.hpp"
#include "edgegrasp/edge_fw/result.hpp"

namespace edgegrasp::edge_fw::calib {

/// How the extrinsic was obtained, when it came from fit_table_extrinsic (informational).
struct FitSummary {
  std::size_t points = 0;
  double rms_px = 0.0;
  double max_px = 0.0;
};

struct Calibration {
  Intrinsics intrinsics;
  RigidTransform T_base_camera;  ///< p_base = R p_camera + t; t = optical centre (mm)
  TablePlane table;              ///< in the base frame
  std::string description;       ///< free text, optional
  std::optional<FitSummary> fit;
};

/// kOk, or the first problem: the intrinsics (validate), a rotation that is not orthonormal
/// within 1e-6 or has det < 0, a non-finite translation, a table normal that is not unit within
/// 1e-6, or a camera that is not strictly above the table (on the normal's side).
Result<void> validate(const Calibration& calibration);

/// The same calibration with intrinsics scaled to frames of width x height (see scaled_to).
Result<Calibration> at_resolution(const Calibration& calibration, int width, int height);

/// The viewing ray of a pixel (undistorted), in the base frame.
Result<Ray> pixel_ray(const Calibration& calibration, const Eigen::Vector2d& pixel);

/// The point of the table plane (lifted by height_mm) that a pixel sees, base frame, mm.
Result<Eigen::Vector3d> pixel_to_table(const Calibration& calibration, const Eigen::Vector2d& pixel,
                                       double height_mm = 0.0);

/// The pixel a base-frame point projects to; kBehindCamera when it is not in front of the camera.
Result<Eigen::Vector2d> base_to_pixel(const Calibration& calibration,
                                      const Eigen::Vector3d& p_base);

}  // namespace edgegrasp::edge_fw::calib
