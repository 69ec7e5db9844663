#include "edgegrasp/edge_fw/calib/rigid_transform.hpp"

#include <Eigen/Dense>
#include <Eigen/SVD>

namespace edgegrasp::edge_fw::calib {

double orthonormality_error(const Eigen::Matrix3d& r) {
  return (r.transpose() * r - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
}

bool is_rotation(const Eigen::Matrix3d& r, double tolerance) {
  return r.allFinite() && orthonormality_error(r) <= tolerance && r.determinant() > 0.0;
}

Eigen::Matrix3d nearest_rotation(const Eigen::Matrix3d& m) {
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(m, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d d = Eigen::Matrix3d::Identity();
  d(2, 2) = (svd.matrixU() * svd.matrixV().transpose()).determinant() < 0.0 ? -1.0 : 1.0;
  return svd.matrixU() * d * svd.matrixV().transpose();
}

}  // namespace edgegrasp::edge_fw::calib
