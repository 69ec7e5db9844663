#pragma once
// Shared fixtures of the edge_calib tests: the simulated camera and a look-at pose builder.
#include <cmath>
#include <cstdint>
#include <random>

#include <Eigen/Dense>

#include "edgegrasp/edge_fw/calib/calibration.hpp"

namespace edgegrasp::edge_fw::calib::testing {

inline Intrinsics sim_intrinsics() {
  Intrinsics k;
  k.image_width = 320;
  k.image_height = 240;
  k.fx = k.fy = 277.0;
  k.cx = 160.0;
  k.cy = 120.0;
  return k;
}

/// tests/data/calib/sim_topdown.json: 600 mm above the table at base (400, 0), image right =
/// base -y, image down = base -x.
inline Calibration sim_topdown() {
  Calibration c;
  c.intrinsics = sim_intrinsics();
  c.T_base_camera.rotation << 0, -1, 0, -1, 0, 0, 0, 0, -1;
  c.T_base_camera.translation = Eigen::Vector3d(400, 0, 600);
  return c;
}

/// T_base_camera of a camera at `eye` looking at `target`, image down along `down_hint`
/// (projected off the optical axis).
inline RigidTransform look_at(const Eigen::Vector3d& eye, const Eigen::Vector3d& target,
                              const Eigen::Vector3d& down_hint = -Eigen::Vector3d::UnitX()) {
  const Eigen::Vector3d z = (target - eye).normalized();
  const Eigen::Vector3d y = (down_hint - down_hint.dot(z) * z).normalized();
  const Eigen::Vector3d x = y.cross(z);
  RigidTransform t;
  t.rotation.col(0) = x;
  t.rotation.col(1) = y;
  t.rotation.col(2) = z;
  t.translation = eye;
  return t;
}

/// Angle of the rotation a^T b (rad).
inline double rotation_angle(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
  return Eigen::AngleAxisd(a.transpose() * b).angle();
}

/// Standard normal samples from mt19937_64 by Box-Muller (the same numbers on every target,
/// unlike std::normal_distribution, whose algorithm is the library's choice).
class Gaussian {
 public:
  explicit Gaussian(std::uint64_t seed) : rng_(seed) {}
  double operator()() {
    constexpr double kTwoPi = 6.283185307179586;
    const double u1 = (static_cast<double>(rng_() >> 11) + 1.0) * 0x1.0p-53;  // (0, 1]
    const double u2 = static_cast<double>(rng_() >> 11) * 0x1.0p-53;          // [0, 1)
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(kTwoPi * u2);
  }

 private:
  std::mt19937_64 rng_;
};

}  // namespace edgegrasp::edge_fw::calib::testing
