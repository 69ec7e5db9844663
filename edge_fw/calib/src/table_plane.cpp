#include "edgegrasp/edge_fw/calib/table_plane.hpp"

#include <cmath>

#include <Eigen/Dense>

#include "format.hpp"

namespace edgegrasp::edge_fw::calib {

Result<Eigen::Vector3d> intersect(const Ray& ray, const TablePlane& plane, double lift_mm) {
  if (!ray.origin.allFinite() || !ray.direction.allFinite() || !plane.normal.allFinite() ||
      !std::isfinite(plane.offset_mm) || !std::isfinite(lift_mm)) {
    return Error{ErrorCode::kInvalidArgument, "ray", "non-finite ray or plane"};
  }
  const double length = ray.direction.norm();
  const double along_normal = plane.normal.dot(ray.direction);
  // 1e-9 is far below any real grazing ray that still hits the table in reach: at 600 mm above
  // the table it would meet the plane 600 km away.
  if (!(length > 0.0) || std::abs(along_normal) < 1e-9 * length) {
    return Error{ErrorCode::kRayParallel, "ray", "parallel to the plane: no intersection"};
  }
  const double s = (plane.offset_mm + lift_mm - plane.normal.dot(ray.origin)) / along_normal;
  if (!(s > 0.0)) {
    return Error{ErrorCode::kBehindCamera, "ray",
                 "the plane is behind the camera along this ray (depth " + detail::num(s) + " mm)"};
  }
  return Eigen::Vector3d(ray.origin + s * ray.direction);
}

}  // namespace edgegrasp::edge_fw::calib
