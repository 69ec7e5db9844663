#pragma once
// Pinhole camera intrinsics with optional radial-tangential (Brown-Conrady, OpenCV's 5-term)
// distortion, stated at one image size.
//
// Pixel convention ("pixel corner" origin): the image spans [0, width] x [0, height]; pixel
// (i, j) covers [i, i+1) x [j, j+1), so its centre is at (i + 0.5, j + 0.5). It is the
// convention of the grasp rectangles (hal/sim's renderer samples pixel centres at +0.5) and
// the one under which a resize by s maps u to s*u exactly, so fx, fy, cx and cy all simply
// scale by the same factor. OpenCV and ROS put pixel centres at integers: their cx, cy are 0.5
// smaller (the JSON loader converts when "pixel_origin" is "centre").
#include <Eigen/Core>

#include "edgegrasp/edge_fw/result.hpp"

namespace edgegrasp::edge_fw::calib {

/// x_d = x(1 + k1 r^2 + k2 r^4 + k3 r^6) + 2 p1 x y + p2 (r^2 + 2 x^2), y_d likewise with p1, p2
/// swapped, on normalised coordinates (x, y) = (X/Z, Y/Z) of the camera frame.
struct Distortion {
  double k1 = 0.0, k2 = 0.0, p1 = 0.0, p2 = 0.0, k3 = 0.0;
  bool is_zero() const noexcept {
    return k1 == 0.0 && k2 == 0.0 && p1 == 0.0 && p2 == 0.0 && k3 == 0.0;
  }
};

/// The camera frame is OpenCV's: x right, y down (as the image axes), z forward along the optical
/// axis; a point (X, Y, Z) with Z > 0 projects to u = fx (x_d) + cx, v = fy (y_d) + cy.
struct Intrinsics {
  int image_width = 0;        ///< px, the size fx..cy are stated at
  int image_height = 0;       ///< px
  double fx = 0.0, fy = 0.0;  ///< px
  double cx = 0.0, cy = 0.0;  ///< px, pixel-corner origin (see above)
  Distortion distortion;
};

/// kOk, or the first field that is out of range: sizes > 0, fx, fy > 0, 0 < cx < width,
/// 0 < cy < height, everything finite.
Result<void> validate(const Intrinsics& intrinsics);

/// The intrinsics for frames resized (not cropped) to width x height: fx, cx scale by
/// width / image_width and fy, cy by height / image_height; distortion is unchanged (it acts on
/// normalised coordinates).
Result<Intrinsics> scaled_to(const Intrinsics& intrinsics, int width, int height);

/// Distortion applied to normalised coordinates.
Eigen::Vector2d distort(const Distortion& distortion, const Eigen::Vector2d& normalised);

/// Pixel of a camera-frame point. Precondition: point.z() > 0 (else the result is meaningless).
Eigen::Vector2d project(const Intrinsics& intrinsics, const Eigen::Vector3d& point_camera);

/// Undistorted normalised coordinates (X/Z, Y/Z) of a pixel, by Newton iteration on the
/// distortion (at most 30 steps, converged at |residual| < 1e-12). kOutsideModel when it does
/// not converge or lands where the lens model folds over (the Jacobian's determinant <= 0).
Result<Eigen::Vector2d> undistort(const Intrinsics& intrinsics, const Eigen::Vector2d& pixel);

}  // namespace edgegrasp::edge_fw::calib
