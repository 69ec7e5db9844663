#include "edgegrasp/sim/shapes.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace edgegrasp::sim {

namespace {

ConvexPolygon rect_part(Vec2 c, double along, double across, double angle) {
  return to_polygon(rotated_rect(c, along, across, angle));
}

std::array<std::uint8_t, 3> random_colour(Rng& rng) {
  // Saturated hues with a mid value, so objects differ from the (mostly desaturated) tables.
  const double hue = rng.uniform(0.0, 6.0);
  const double sat = rng.uniform(0.45, 0.95);
  const double val = rng.uniform(0.45, 0.95);
  const double c = val * sat;
  const double x = c * (1.0 - std::abs(std::fmod(hue, 2.0) - 1.0));
  double r = 0.0, g = 0.0, b = 0.0;
  switch (static_cast<int>(hue)) {
    case 0:
      r = c, g = x;
      break;
    case 1:
      r = x, g = c;
      break;
    case 2:
      g = c, b = x;
      break;
    case 3:
      g = x, b = c;
      break;
    case 4:
      r = x, b = c;
      break;
    default:
      r = c, b = x;
      break;
  }
  const double m = val - c;
  auto to_byte = [](double v) {
    return static_cast<std::uint8_t>(std::clamp(v * 255.0, 0.0, 255.0));
  };
  return {to_byte(r + m), to_byte(g + m), to_byte(b + m)};
}

}  // namespace

std::string_view to_string(ShapeKind kind) {
  switch (kind) {
    case ShapeKind::kBox:
      return "box";
    case ShapeKind::kCylinder:
      return "cylinder";
    case ShapeKind::kBar:
      return "bar";
    case ShapeKind::kLShape:
      return "l-shape";
    case ShapeKind::kPolygon:
      return "polygon";
  }
  return "unknown";
}

SceneObject make_object(ShapeKind kind, Vec2 centre, double max_opening, Rng& rng) {
  SceneObject obj;
  obj.kind = kind;
  obj.colour = random_colour(rng);
  const double angle = rng.uniform(-std::numbers::pi, std::numbers::pi);
  // The graspable dimension stays below ~80 % of the opening so that the margins fit.
  const double fit = 0.8 * max_opening;
  switch (kind) {
    case ShapeKind::kBox: {
      const double a = rng.uniform(18.0, fit);
      const double b = rng.uniform(18.0, std::min(1.6 * fit, 110.0));
      obj.parts.push_back(rect_part(centre, std::max(a, b), std::min(a, b), angle));
      break;
    }
    case ShapeKind::kCylinder: {
      const double radius = rng.uniform(9.0, 0.5 * fit);
      ConvexPolygon circle;
      constexpr int kSides = 32;  // chord error 0.5 % of the radius; grasp normals every 11.25 deg
      for (int i = 0; i < kSides; ++i) {
        const double t = angle + 2.0 * std::numbers::pi * i / kSides;
        circle.push_back({centre.x + radius * std::cos(t), centre.y + radius * std::sin(t)});
      }
      make_positive_orientation(circle);
      obj.parts.push_back(std::move(circle));
      break;
    }
    case ShapeKind::kBar: {
      obj.parts.push_back(
          rect_part(centre, rng.uniform(50.0, 120.0), rng.uniform(6.0, 14.0), angle));
      break;
    }
    case ShapeKind::kLShape: {
      const double arm_a = rng.uniform(35.0, 75.0);
      const double arm_b = rng.uniform(30.0, 60.0);
      const double thick = rng.uniform(10.0, 22.0);
      const Vec2 u{std::cos(angle), std::sin(angle)};
      const Vec2 v{-u.y, u.x};
      // Arm A along u from the corner, arm B along v; they overlap in the corner square.
      const Vec2 corner = centre - (0.3 * arm_a) * u - (0.3 * arm_b) * v;
      obj.parts.push_back(rect_part(corner + (0.5 * arm_a - 0.5 * thick) * u, arm_a, thick, angle));
      obj.parts.push_back(rect_part(corner + (0.5 * arm_b - 0.5 * thick) * v, arm_b, thick,
                                    angle + 0.5 * std::numbers::pi));
      break;
    }
    case ShapeKind::kPolygon: {
      // Nearly point-symmetric vertex sets give the roughly parallel opposite faces that make a
      // convex object graspable; the jitter keeps faces irregular (some fall outside the cone).
      const int half = rng.uniform_int(3, 5);
      const double radius = rng.uniform(12.0, 0.5 * fit);
      std::vector<Vec2> points;
      for (int i = 0; i < half; ++i) {
        const double t = angle + std::numbers::pi * (i + rng.uniform(-0.3, 0.3)) / half;
        const double r = radius * rng.uniform(0.6, 1.0);
        const Vec2 q{r * std::cos(t), r * std::sin(t)};
        points.push_back(centre + q);
        points.push_back(centre - q + Vec2{rng.uniform(-2.0, 2.0), rng.uniform(-2.0, 2.0)});
      }
      ConvexPolygon hull = convex_hull(std::move(points));
      make_positive_orientation(hull);
      obj.parts.push_back(std::move(hull));
      break;
    }
  }
  return obj;
}

}  // namespace edgegrasp::sim
