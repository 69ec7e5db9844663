#include "edgegrasp/edge_fw/calib/table_fit.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include <Eigen/Dense>
#include <Eigen/SVD>

#include "format.hpp"

namespace edgegrasp::edge_fw::calib {
namespace {

using detail::num;

Error degenerate(const std::string& message) {
  return Error{ErrorCode::kDegenerate, "points", message};
}

std::string index(std::size_t i) {
  return std::to_string(i);
}

// sqrt(smallest / largest eigenvalue) of the 2D scatter: 0 for collinear points, 1 for an
// isotropic spread.
double spread_ratio(const std::vector<Eigen::Vector2d>& p) {
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (const auto& q : p) mean += q;
  mean /= static_cast<double>(p.size());
  Eigen::Matrix2d scatter = Eigen::Matrix2d::Zero();
  for (const auto& q : p) scatter += (q - mean) * (q - mean).transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(scatter);
  const double hi = eig.eigenvalues()(1);
  const double lo = std::max(eig.eigenvalues()(0), 0.0);
  return hi > 0.0 ? std::sqrt(lo / hi) : 0.0;
}

// Hartley normalisation: centroid to the origin, mean distance sqrt(2).
Eigen::Matrix3d normalising_transform(const std::vector<Eigen::Vector2d>& p) {
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (const auto& q : p) mean += q;
  mean /= static_cast<double>(p.size());
  double mean_dist = 0.0;
  for (const auto& q : p) mean_dist += (q - mean).norm();
  mean_dist /= static_cast<double>(p.size());
  const double s = std::sqrt(2.0) / mean_dist;
  Eigen::Matrix3d t;
  t << s, 0.0, -s * mean.x(), 0.0, s, -s * mean.y(), 0.0, 0.0, 1.0;
  return t;
}

Eigen::Vector2d apply_h(const Eigen::Matrix3d& h, const Eigen::Vector2d& p) {
  return (h * p.homogeneous()).hnormalized();
}

Eigen::Matrix3d so3_exp(const Eigen::Vector3d& w) {
  const double theta = w.norm();
  if (theta < 1e-12) {
    Eigen::Matrix3d r = Eigen::Matrix3d::Identity();
    r(0, 1) = -w.z();
    r(0, 2) = w.y();
    r(1, 0) = w.z();
    r(1, 2) = -w.x();
    r(2, 0) = -w.y();
    r(2, 1) = w.x();
    return r;
  }
  return Eigen::AngleAxisd(theta, w / theta).toRotationMatrix();
}

// Reprojection residuals (px, 2 per point) of the camera pose T_camera_table; false when a point
// is not in front of the camera.
bool residuals(const Intrinsics& k, std::span<const PointCorrespondence> pts,
               const Eigen::Matrix3d& r, const Eigen::Vector3d& t, Eigen::VectorXd& out) {
  out.resize(static_cast<Eigen::Index>(2 * pts.size()));
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const Eigen::Vector3d p =
        r * Eigen::Vector3d(pts[i].table_mm.x(), pts[i].table_mm.y(), 0.0) + t;
    if (!(p.z() > 0.0)) return false;
    const Eigen::Vector2d d = project(k, p) - pts[i].pixel;
    out(static_cast<Eigen::Index>(2 * i)) = d.x();
    out(static_cast<Eigen::Index>(2 * i + 1)) = d.y();
  }
  return true;
}

double cost_of(const Intrinsics& k, std::span<const PointCorrespondence> pts,
               const Eigen::Matrix3d& r, const Eigen::Vector3d& t) {
  Eigen::VectorXd res;
  if (!residuals(k, pts, r, t, res)) return std::numeric_limits<double>::infinity();
  return res.squaredNorm();
}

// Left-perturbation update: R <- exp(delta[0..2]) R, t <- t + delta[3..5].
void update(const Eigen::Matrix<double, 6, 1>& delta, Eigen::Matrix3d& r, Eigen::Vector3d& t) {
  r = so3_exp(delta.head<3>()) * r;
  t += delta.tail<3>();
}

// Central-difference Jacobian of the residuals in the update's 6 parameters. Steps: 1e-6 rad
// and 1e-6 of the distance (about 1e-3 px of change at 600 mm, fx = 277: well above rounding,
// truncation error ~ step^2).
bool jacobian(const Intrinsics& k, std::span<const PointCorrespondence> pts,
              const Eigen::Matrix3d& r, const Eigen::Vector3d& t, Eigen::MatrixXd& j) {
  j.resize(static_cast<Eigen::Index>(2 * pts.size()), 6);
  const double step_t = 1e-6 * std::max(1.0, t.norm());
  Eigen::VectorXd plus, minus;
  for (int p = 0; p < 6; ++p) {
    const double h = p < 3 ? 1e-6 : step_t;
    Eigen::Matrix<double, 6, 1> delta = Eigen::Matrix<double, 6, 1>::Zero();
    delta(p) = h;
    Eigen::Matrix3d rp = r, rm = r;
    Eigen::Vector3d tp = t, tm = t;
    update(delta, rp, tp);
    update(-delta, rm, tm);
    if (!residuals(k, pts, rp, tp, plus) || !residuals(k, pts, rm, tm, minus)) return false;
    j.col(p) = (plus - minus) / (2.0 * h);
  }
  return true;
}

Error check_input(const Intrinsics& k, std::span<const PointCorrespondence> pts) {
  if (auto valid = validate(k); !valid) return valid.error();
  if (pts.size() < 4) {
    return Error{ErrorCode::kTooFewPoints, "points",
                 "need at least 4 points (got " + std::to_string(pts.size()) + ")"};
  }
  for (std::size_t i = 0; i < pts.size(); ++i) {
    if (!pts[i].pixel.allFinite() || !pts[i].table_mm.allFinite()) {
      return Error{ErrorCode::kInvalidArgument, "points[" + index(i) + "]", "must be finite"};
    }
  }
  // O(N^2): calibration targets have tens of points.
  for (std::size_t i = 0; i < pts.size(); ++i) {
    for (std::size_t j = i + 1; j < pts.size(); ++j) {
      if ((pts[i].table_mm - pts[j].table_mm).norm() < 1e-6) {
        return degenerate("points " + index(i) + " and " + index(j) +
                          " are duplicates: the same table position (" + num(pts[i].table_mm.x()) +
                          ", " + num(pts[i].table_mm.y()) + ") mm");
      }
      if ((pts[i].pixel - pts[j].pixel).norm() < 1e-6) {
        return degenerate("points " + index(i) + " and " + index(j) +
                          " are duplicates: the same pixel (" + num(pts[i].pixel.x()) + ", " +
                          num(pts[i].pixel.y()) + ")");
      }
    }
  }
  return {};
}

// Four points determine a homography only when no three of them are collinear.
Error check_four(const std::vector<Eigen::Vector2d>& p, const char* what) {
  double d2max = 0.0;
  for (std::size_t i = 0; i < 4; ++i) {
    for (std::size_t j = i + 1; j < 4; ++j) d2max = std::max(d2max, (p[i] - p[j]).squaredNorm());
  }
  for (std::size_t skip = 0; skip < 4; ++skip) {
    std::size_t idx[3];
    std::size_t n = 0;
    for (std::size_t i = 0; i < 4; ++i) {
      if (i != skip) idx[n++] = i;
    }
    const Eigen::Vector2d a = p[idx[1]] - p[idx[0]];
    const Eigen::Vector2d b = p[idx[2]] - p[idx[0]];
    const double twice_area = std::abs(a.x() * b.y() - a.y() * b.x());
    if (twice_area < 1e-3 * d2max) {
      return degenerate(std::string("points ") + index(idx[0]) + ", " + index(idx[1]) + " and " +
                        index(idx[2]) + " are collinear " + what +
                        ": 4 points must have no 3 on a line");
    }
  }
  return {};
}

}  // namespace

Result<FitResult> fit_table_extrinsic(const Intrinsics& k, std::span<const PointCorrespondence> pts,
                                      const FitOptions& options) {
  if (Error e = check_input(k, pts); !e.ok()) return e;
  const std::size_t n = pts.size();

  std::vector<Eigen::Vector2d> table(n), image(n);
  for (std::size_t i = 0; i < n; ++i) {
    table[i] = pts[i].table_mm;
    Result<Eigen::Vector2d> m = undistort(k, pts[i].pixel);
    if (!m) return Error{m.error().code, "points[" + index(i) + "]", m.error().message};
    image[i] = *m;
  }
  // 1e-3: the minor axis of the spread under 0.1 % of the major one; noise then decides the pose
  // about the line, so the fit would be meaningless even if the algebra went through.
  if (spread_ratio(table) < 1e-3) {
    return degenerate("the table points are collinear (they must span an area)");
  }
  if (spread_ratio(image) < 1e-3) {
    return degenerate("the image points are collinear: the camera sees the table edge-on");
  }
  if (n == 4) {
    if (Error e = check_four(table, "on the table"); !e.ok()) return e;
    if (Error e = check_four(image, "in the image"); !e.ok()) return e;
  }

  // DLT for normalised-image = H table (homogeneous), both sides Hartley-normalised.
  const Eigen::Matrix3d t_table = normalising_transform(table);
  const Eigen::Matrix3d t_image = normalising_transform(image);
  Eigen::MatrixXd a(static_cast<Eigen::Index>(2 * n), 9);
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector2d s = apply_h(t_table, table[i]);
    const Eigen::Vector2d d = apply_h(t_image, image[i]);
    const auto row = static_cast<Eigen::Index>(2 * i);
    a.row(row) << -s.x(), -s.y(), -1.0, 0.0, 0.0, 0.0, d.x() * s.x(), d.x() * s.y(), d.x();
    a.row(row + 1) << 0.0, 0.0, 0.0, -s.x(), -s.y(), -1.0, d.y() * s.x(), d.y() * s.y(), d.y();
  }
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(a, Eigen::ComputeFullV);
  const Eigen::VectorXd& sv = svd.singularValues();
  // A second (near-)null direction: the homography is not determined by these points.
  if (!(sv(7) > 1e-9 * sv(0))) {
    return degenerate("the points do not determine a homography (rank-deficient)");
  }
  const Eigen::VectorXd h9 = svd.matrixV().col(8);
  Eigen::Matrix3d hn;
  hn << h9(0), h9(1), h9(2), h9(3), h9(4), h9(5), h9(6), h9(7), h9(8);
  const Eigen::Matrix3d h = t_image.inverse() * hn * t_table;

  // H ~ [r1 r2 t] (the table's z = 0 drops r3). Scale from the two rotation columns, sign so
  // that the points are in front of the camera.
  double lambda = 2.0 / (h.col(0).norm() + h.col(1).norm());
  std::size_t in_front = 0;
  for (std::size_t i = 0; i < n; ++i) {
    in_front += (h.row(2).dot(table[i].homogeneous()) * lambda > 0.0) ? 1U : 0U;
  }
  if (in_front != n && in_front != 0) {
    return degenerate("the homography puts " + std::to_string(in_front) + " of " +
                      std::to_string(n) + " points in front of the camera: inconsistent points");
  }
  if (in_front == 0) lambda = -lambda;
  Eigen::Matrix3d r0;
  r0.col(0) = lambda * h.col(0);
  r0.col(1) = lambda * h.col(1);
  r0.col(2) = r0.col(0).cross(r0.col(1));
  Eigen::Matrix3d r = nearest_rotation(r0);
  Eigen::Vector3d t = lambda * h.col(2);

  FitResult out;
  const double initial_cost = cost_of(k, pts, r, t);
  if (!std::isfinite(initial_cost)) {
    return degenerate("the initial pose puts points behind the camera: inconsistent points");
  }
  out.initial_rms_px = std::sqrt(initial_cost / static_cast<double>(n));

  // Levenberg-Marquardt (Marquardt's diagonal scaling) on the pixel reprojection error.
  double cost = initial_cost;
  double mu = -1.0;
  bool converged = false;
  Eigen::MatrixXd j;
  Eigen::VectorXd res;
  for (int iter = 0; iter < options.max_iterations && !converged; ++iter) {
    out.iterations = iter + 1;
    if (!jacobian(k, pts, r, t, j) || !residuals(k, pts, r, t, res)) break;
    const Eigen::Matrix<double, 6, 6> jtj = j.transpose() * j;
    const Eigen::Matrix<double, 6, 1> g = j.transpose() * res;
    if (mu < 0.0) mu = 1e-3 * jtj.diagonal().maxCoeff();
    bool stepped = false;
    while (!stepped) {
      Eigen::Matrix<double, 6, 6> damped = jtj;
      damped.diagonal() += mu * jtj.diagonal();
      const Eigen::Matrix<double, 6, 1> delta = damped.ldlt().solve(-g);
      Eigen::Matrix3d r_new = r;
      Eigen::Vector3d t_new = t;
      update(delta, r_new, t_new);
      const double cost_new = cost_of(k, pts, r_new, t_new);
      if (cost_new < cost) {
        const double decrease = cost - cost_new;
        r = nearest_rotation(r_new);
        t = t_new;
        cost = cost_new;
        mu = std::max(mu * 0.1, 1e-12);
        stepped = true;
        // Done when a step gains less than 1e-12 of the cost or moves by less than 1e-10
        // (rad, or relative to the distance).
        converged = decrease <= 1e-12 * cost_new ||
                    (delta.head<3>().norm() < 1e-10 && delta.tail<3>().norm() < 1e-10 * t.norm());
      } else {
        mu *= 10.0;
        // No step decreases the cost: at the minimum up to rounding.
        if (mu > 1e16 * std::max(1.0, jtj.diagonal().maxCoeff())) {
          converged = true;
          break;
        }
      }
    }
  }
  if (!converged) {
    return Error{ErrorCode::kNotConverged, "points",
                 "the refinement did not converge in " + std::to_string(options.max_iterations) +
                     " iterations"};
  }

  out.T_table_camera = RigidTransform{r, t}.inverse();
  if (!(out.T_table_camera.translation.z() > 0.0)) {
    return Error{ErrorCode::kInvalidArgument, "points",
                 "the camera comes out " + num(-out.T_table_camera.translation.z()) +
                     " mm below the table: the table x, y axes are left-handed seen from "
                     "above (swap x and y, or negate one)"};
  }
  residuals(k, pts, r, t, res);
  out.residuals_px.resize(n);
  double sum2 = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const double e = std::hypot(res(static_cast<Eigen::Index>(2 * i)),
                                res(static_cast<Eigen::Index>(2 * i + 1)));
    out.residuals_px[i] = e;
    sum2 += e * e;
    out.max_px = std::max(out.max_px, e);
  }
  out.rms_px = std::sqrt(sum2 / static_cast<double>(n));
  return out;
}

Calibration calibration_from_fit(const Intrinsics& k, const FitResult& fit,
                                 double table_height_mm) {
  Calibration c;
  c.intrinsics = k;
  const RigidTransform base_from_table{Eigen::Matrix3d::Identity(),
                                       Eigen::Vector3d(0.0, 0.0, table_height_mm)};
  c.T_base_camera = base_from_table * fit.T_table_camera;
  c.table = TablePlane::at_height(table_height_mm);
  c.fit = FitSummary{fit.residuals_px.size(), fit.rms_px, fit.max_px};
  return c;
}

}  // namespace edgegrasp::edge_fw::calib
