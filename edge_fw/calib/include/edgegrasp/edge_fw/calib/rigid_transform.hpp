#pragma once
// A rigid transform T_a_b: maps coordinates in frame b to frame a, p_a = R p_b + t (mm).
// T_base_camera's columns of R are the camera's x, y, z axes in the base frame and t is the
// camera's optical centre in the base frame.
#include <Eigen/Core>

namespace edgegrasp::edge_fw::calib {

struct RigidTransform {
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();  ///< mm

  Eigen::Vector3d apply(const Eigen::Vector3d& p) const { return rotation * p + translation; }
  RigidTransform inverse() const {
    return {rotation.transpose(), -(rotation.transpose() * translation)};
  }
  /// (this * other): applies other first.
  RigidTransform operator*(const RigidTransform& other) const {
    return {rotation * other.rotation, rotation * other.translation + translation};
  }
};

/// max |R^T R - I| over the entries: ~0 for a rotation (or a reflection).
double orthonormality_error(const Eigen::Matrix3d& r);

/// True when r is finite, orthonormal within `tolerance` (orthonormality_error) and det(r) > 0.
bool is_rotation(const Eigen::Matrix3d& r, double tolerance = 1e-6);

/// The nearest rotation to m in the Frobenius norm (SVD, U V^T with the sign of det fixed).
Eigen::Matrix3d nearest_rotation(const Eigen::Matrix3d& m);

}  // namespace edgegrasp::edge_fw::calib
