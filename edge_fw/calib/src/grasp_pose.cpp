#include "edgegrasp/edge_fw/calib/grasp_pose.hpp"

#include <cmath>
#include <numbers>
#include <string>

#include <Eigen/Dense>

#include "format.hpp"

namespace edgegrasp::edge_fw::calib {
namespace {

using detail::num;

Error invalid(const std::string& field, const std::string& message) {
  return Error{ErrorCode::kInvalidArgument, field, message};
}

// The point of the jaw plane a pixel sees; errors keep their code and name the pixel's role.
Result<Eigen::Vector3d> jaw_plane_point(const Calibration& c, const Eigen::Vector2d& pixel,
                                        double lift_mm, const char* role) {
  Result<Ray> ray = pixel_ray(c, pixel);
  if (!ray) return Error{ray.error().code, role, ray.error().message};
  Result<Eigen::Vector3d> p = intersect(*ray, c.table, lift_mm);
  if (!p) return Error{p.error().code, role, p.error().message};
  return p;
}

}  // namespace

double wrap_half_turn(double angle_rad) {
  constexpr double kPi = std::numbers::pi;
  double a = angle_rad - kPi * std::floor((angle_rad + 0.5 * kPi) / kPi);
  // Rounding can land exactly on +pi/2 (or a hair below -pi/2) for inputs near the boundary.
  if (a >= 0.5 * kPi) a -= kPi;
  if (a < -0.5 * kPi) a += kPi;
  return a;
}

Result<GraspPose> to_grasp_pose(const GraspPx& g, const Calibration& calibration,
                                const GraspOptions& options) {
  const struct {
    const char* name;
    double value;
  } fields[] = {{"grasp.cx", g.cx},       {"grasp.cy", g.cy},
                {"grasp.width", g.width}, {"grasp.height", g.height},
                {"grasp.angle", g.angle}, {"options.grasp_height_mm", options.grasp_height_mm}};
  for (const auto& f : fields) {
    if (!std::isfinite(f.value))
      return invalid(f.name, "must be finite (got " + num(f.value) + ")");
  }
  if (g.width < 0.0) return invalid("grasp.width", "must be >= 0 (got " + num(g.width) + ")");
  if (g.height < 0.0) return invalid("grasp.height", "must be >= 0 (got " + num(g.height) + ")");
  if (options.grasp_height_mm < 0.0) {
    return invalid("options.grasp_height_mm",
                   "must be >= 0 (got " + num(options.grasp_height_mm) + ")");
  }
  if (options.depth_mm && !(std::isfinite(*options.depth_mm) && *options.depth_mm > 0.0)) {
    return invalid("options.depth_mm",
                   "must be finite and > 0 (got " + num(*options.depth_mm) + ")");
  }
  if (auto valid = validate(calibration); !valid) return valid.error();

  // Intrinsics at the frame's resolution.
  Calibration c = calibration;
  if (options.image_width != 0 || options.image_height != 0) {
    Result<Calibration> scaled =
        at_resolution(calibration, options.image_width, options.image_height);
    if (!scaled) return Error{scaled.error().code, "options.image_size", scaled.error().message};
    c = *std::move(scaled);
  }
  const Eigen::Vector3d& n = c.table.normal;

  const Eigen::Vector2d centre_px(g.cx, g.cy);
  Result<Ray> centre_ray = pixel_ray(c, centre_px);
  if (!centre_ray)
    return Error{centre_ray.error().code, "grasp.centre", centre_ray.error().message};

  // The plane the jaws close in, as a lift of the table plane along its normal.
  double lift_mm = options.grasp_height_mm;
  if (options.depth_mm) {
    const Eigen::Vector3d at_depth = centre_ray->origin + *options.depth_mm * centre_ray->direction;
    lift_mm = c.table.height_of(at_depth);
  }
  // Reject a centre that misses the plane before the jaws, so the error names the centre.
  if (Result<Eigen::Vector3d> p = intersect(*centre_ray, c.table, lift_mm); !p) {
    return Error{p.error().code, "grasp.centre", p.error().message};
  }

  const Eigen::Vector2d along(std::cos(g.angle), std::sin(g.angle));  // image axes, y down
  const Eigen::Vector2d across(-along.y(), along.x());
  const double half_w = 0.5 * g.width;
  Result<Eigen::Vector3d> jaw0 =
      jaw_plane_point(c, centre_px - half_w * along, lift_mm, "grasp.jaw[0]");
  if (!jaw0) return jaw0.error();
  Result<Eigen::Vector3d> jaw1 =
      jaw_plane_point(c, centre_px + half_w * along, lift_mm, "grasp.jaw[1]");
  if (!jaw1) return jaw1.error();

  // The closing direction from the jaw points, or, for a rectangle narrower than a pixel, from
  // points 0.5 px either side (the opening is still the jaw points' distance).
  Eigen::Vector3d dir = *jaw1 - *jaw0;
  if (half_w < 0.5) {
    Result<Eigen::Vector3d> q0 =
        jaw_plane_point(c, centre_px - 0.5 * along, lift_mm, "grasp.direction[0]");
    if (!q0) return q0.error();
    Result<Eigen::Vector3d> q1 =
        jaw_plane_point(c, centre_px + 0.5 * along, lift_mm, "grasp.direction[1]");
    if (!q1) return q1.error();
    dir = *q1 - *q0;
  }
  dir -= dir.dot(n) * n;  // in the jaw plane already; removes rounding
  if (!(dir.norm() > 0.0)) return invalid("grasp.angle", "no closing direction in the plane");
  dir.normalize();

  // Yaw: from the base x axis projected onto the table, about the table normal.
  Eigen::Vector3d e1 = Eigen::Vector3d::UnitX() - n.x() * n;
  if (e1.norm() < 1e-6) {
    return Error{ErrorCode::kInvalidArgument, "table.normal",
                 "parallel to the base x axis: yaw is undefined"};
  }
  e1.normalize();
  const Eigen::Vector3d e2 = n.cross(e1);
  const double yaw = wrap_half_turn(std::atan2(dir.dot(e2), dir.dot(e1)));

  GraspPose pose;
  pose.jaw_points_mm = {*jaw0, *jaw1};
  pose.position_mm = 0.5 * (*jaw0 + *jaw1);
  pose.opening_mm = (*jaw1 - *jaw0).norm();
  pose.height_above_table_mm = lift_mm;
  pose.yaw_rad = yaw;
  pose.closing_axis = std::cos(yaw) * e1 + std::sin(yaw) * e2;
  pose.approach = options.approach == ApproachAxis::kTableNormal
                      ? Eigen::Vector3d(-n)
                      : Eigen::Vector3d(centre_ray->direction.normalized());

  const double half_h = 0.5 * g.height;
  if (half_h > 0.0) {
    Result<Eigen::Vector3d> p0 =
        jaw_plane_point(c, centre_px - half_h * across, lift_mm, "grasp.plate[0]");
    if (!p0) return p0.error();
    Result<Eigen::Vector3d> p1 =
        jaw_plane_point(c, centre_px + half_h * across, lift_mm, "grasp.plate[1]");
    if (!p1) return p1.error();
    pose.plate_mm = (*p1 - *p0).norm();
  }

  // Gripper frame: z = approach, x = the closing axis made orthogonal to it (a no-op for the
  // table-normal approach), y completes a right-handed frame.
  const Eigen::Vector3d z = pose.approach;
  Eigen::Vector3d x = pose.closing_axis - pose.closing_axis.dot(z) * z;
  if (x.norm() < 1e-9) {
    return Error{ErrorCode::kRayParallel, "grasp.centre",
                 "the approach ray runs along the closing axis"};
  }
  x.normalize();
  pose.orientation.col(0) = x;
  pose.orientation.col(1) = z.cross(x);
  pose.orientation.col(2) = z;
  return pose;
}

}  // namespace edgegrasp::edge_fw::calib
