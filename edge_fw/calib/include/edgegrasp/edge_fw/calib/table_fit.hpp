#pragma once
// Fits the camera pose from N >= 4 image points with known table coordinates (a planar target
// or marks on the table): normalised DLT homography (Hartley; Eigen SVD) on undistorted
// normalised coordinates -> decomposition into R, t (R orthonormalised by SVD, the sign chosen
// so that the points are in front of the camera) -> Levenberg-Marquardt on the reprojection
// error in pixels (distortion included).
#include <cstddef>
#include <span>
#include <vector>

#include <Eigen/Core>

#include "edgegrasp/edge_fw/calib/calibration.hpp"
#include "edgegrasp/edge_fw/calib/intrinsics.hpp"
#include "edgegrasp/edge_fw/calib/rigid_transform.hpp"
#include "edgegrasp/edge_fw/result.hpp"

namespace edgegrasp::edge_fw::calib {

/// One marked point: where it is in the image and where it is on the table. The table frame:
/// x, y on the table surface (mm), z = 0 on it and pointing up towards the camera, so x, y
/// must be right-handed seen from above (x forward, y left, as the robot base usually is).
struct PointCorrespondence {
  Eigen::Vector2d pixel = Eigen::Vector2d::Zero();     ///< px, pixel-corner origin
  Eigen::Vector2d table_mm = Eigen::Vector2d::Zero();  ///< mm, table frame
};

struct FitOptions {
  int max_iterations = 100;  ///< Levenberg-Marquardt iterations
};

struct FitResult {
  RigidTransform T_table_camera;     ///< p_table = R p_camera + t
  std::vector<double> residuals_px;  ///< per point, |reprojected - measured|
  double rms_px = 0.0;               ///< sqrt(mean residual^2)
  double max_px = 0.0;
  double initial_rms_px = 0.0;  ///< of the homography's pose, before refinement
  int iterations = 0;
};

/// Refuses: fewer than 4 points (kTooFewPoints); non-finite values (kInvalidArgument); two
/// points at the same table position or pixel (within 1e-6), all points collinear on the table
/// or in the image, 3 of 4 points collinear, a rank-deficient homography (kDegenerate); points
/// on both sides of the camera; a camera below the table, which means the table axes were
/// given left-handed (kInvalidArgument); a pixel outside the lens model (kOutsideModel).
Result<FitResult> fit_table_extrinsic(const Intrinsics& intrinsics,
                                      std::span<const PointCorrespondence> points,
                                      const FitOptions& options = {});

/// The calibration the fit gives when the table frame is the base frame raised by
/// table_height_mm: T_base_camera = (0, 0, table_height_mm) + T_table_camera, table z = height.
Calibration calibration_from_fit(const Intrinsics& intrinsics, const FitResult& fit,
                                 double table_height_mm = 0.0);

}  // namespace edgegrasp::edge_fw::calib
