#include "edgegrasp/edge_fw/calib/intrinsics.hpp"

#include <cmath>
#include <string>

#include <Eigen/Dense>

#include "format.hpp"

namespace edgegrasp::edge_fw::calib {
namespace {

using detail::num;

Error bad(const std::string& field, const std::string& message) {
  return Error{ErrorCode::kBadField, "intrinsics." + field, message};
}

// Jacobian of distort() at normalised point p (d x_d / d x etc.).
Eigen::Matrix2d distortion_jacobian(const Distortion& d, const Eigen::Vector2d& p) {
  const double x = p.x();
  const double y = p.y();
  const double r2 = x * x + y * y;
  const double radial = 1.0 + r2 * (d.k1 + r2 * (d.k2 + r2 * d.k3));
  const double dradial_dr2 = d.k1 + r2 * (2.0 * d.k2 + 3.0 * r2 * d.k3);
  Eigen::Matrix2d j;
  j(0, 0) = radial + 2.0 * x * x * dradial_dr2 + 2.0 * d.p1 * y + 6.0 * d.p2 * x;
  j(0, 1) = 2.0 * x * y * dradial_dr2 + 2.0 * d.p1 * x + 2.0 * d.p2 * y;
  j(1, 0) = 2.0 * x * y * dradial_dr2 + 2.0 * d.p1 * x + 2.0 * d.p2 * y;
  j(1, 1) = radial + 2.0 * y * y * dradial_dr2 + 6.0 * d.p1 * y + 2.0 * d.p2 * x;
  return j;
}

}  // namespace

Result<void> validate(const Intrinsics& k) {
  if (k.image_width <= 0) return bad("image_width", "must be > 0 (got " + num(k.image_width) + ")");
  if (k.image_height <= 0) {
    return bad("image_height", "must be > 0 (got " + num(k.image_height) + ")");
  }
  if (!std::isfinite(k.fx) || k.fx <= 0.0) return bad("fx", "must be > 0 (got " + num(k.fx) + ")");
  if (!std::isfinite(k.fy) || k.fy <= 0.0) return bad("fy", "must be > 0 (got " + num(k.fy) + ")");
  if (!std::isfinite(k.cx) || k.cx <= 0.0 || k.cx >= k.image_width) {
    return bad("cx", "must be inside (0, image_width = " + num(k.image_width) + ") (got " +
                         num(k.cx) + ")");
  }
  if (!std::isfinite(k.cy) || k.cy <= 0.0 || k.cy >= k.image_height) {
    return bad("cy", "must be inside (0, image_height = " + num(k.image_height) + ") (got " +
                         num(k.cy) + ")");
  }
  const Distortion& d = k.distortion;
  const struct {
    const char* name;
    double value;
  } terms[] = {{"k1", d.k1}, {"k2", d.k2}, {"p1", d.p1}, {"p2", d.p2}, {"k3", d.k3}};
  for (const auto& t : terms) {
    if (!std::isfinite(t.value)) {
      return bad(std::string("distortion.") + t.name, "must be finite (got " + num(t.value) + ")");
    }
  }
  return {};
}

Result<Intrinsics> scaled_to(const Intrinsics& k, int width, int height) {
  if (auto valid = validate(k); !valid) return valid.error();
  if (width <= 0 || height <= 0) {
    return Error{ErrorCode::kInvalidArgument, "image size",
                 "must be > 0 (got " + num(width) + " x " + num(height) + ")"};
  }
  if (width == k.image_width && height == k.image_height) return k;
  // Pixel-corner origin: a resize by s maps every image coordinate u to s * u, the principal
  // point included, so no 0.5 offsets appear here (they would with integer pixel centres:
  // c' = s (c + 0.5) - 0.5).
  const double sx = static_cast<double>(width) / k.image_width;
  const double sy = static_cast<double>(height) / k.image_height;
  Intrinsics out = k;
  out.image_width = width;
  out.image_height = height;
  out.fx = k.fx * sx;
  out.cx = k.cx * sx;
  out.fy = k.fy * sy;
  out.cy = k.cy * sy;
  return out;
}

Eigen::Vector2d distort(const Distortion& d, const Eigen::Vector2d& p) {
  const double x = p.x();
  const double y = p.y();
  const double r2 = x * x + y * y;
  const double radial = 1.0 + r2 * (d.k1 + r2 * (d.k2 + r2 * d.k3));
  return {x * radial + 2.0 * d.p1 * x * y + d.p2 * (r2 + 2.0 * x * x),
          y * radial + d.p1 * (r2 + 2.0 * y * y) + 2.0 * d.p2 * x * y};
}

Eigen::Vector2d project(const Intrinsics& k, const Eigen::Vector3d& p) {
  const Eigen::Vector2d normalised(p.x() / p.z(), p.y() / p.z());
  const Eigen::Vector2d d = k.distortion.is_zero() ? normalised : distort(k.distortion, normalised);
  return {k.fx * d.x() + k.cx, k.fy * d.y() + k.cy};
}

Result<Eigen::Vector2d> undistort(const Intrinsics& k, const Eigen::Vector2d& pixel) {
  if (!pixel.allFinite()) {
    return Error{ErrorCode::kInvalidArgument, "pixel",
                 "must be finite (got " + num(pixel.x()) + ", " + num(pixel.y()) + ")"};
  }
  const Eigen::Vector2d target((pixel.x() - k.cx) / k.fx, (pixel.y() - k.cy) / k.fy);
  if (k.distortion.is_zero()) return target;
  // Newton on distort(p) = target from p = target; the distortion of a real lens is close to
  // the identity inside the image, so this converges in 3-6 steps there.
  constexpr int kMaxSteps = 30;
  constexpr double kTolerance = 1e-12;  // normalised units: ~3e-10 px at fx = 277
  Eigen::Vector2d p = target;
  for (int step = 0; step < kMaxSteps; ++step) {
    const Eigen::Vector2d r = distort(k.distortion, p) - target;
    const Eigen::Matrix2d j = distortion_jacobian(k.distortion, p);
    if (!(j.determinant() > 0.0)) break;  // folded region (or NaN): no unique inverse here
    if (r.norm() < kTolerance) return p;
    p -= j.inverse() * r;
    if (!p.allFinite()) break;
  }
  if (p.allFinite() && (distort(k.distortion, p) - target).norm() < kTolerance &&
      distortion_jacobian(k.distortion, p).determinant() > 0.0) {
    return p;
  }
  return Error{ErrorCode::kOutsideModel, "pixel",
               "undistortion did not converge at (" + num(pixel.x()) + ", " + num(pixel.y()) +
                   "): outside the range the lens model is valid for"};
}

}  // namespace edgegrasp::edge_fw::calib
