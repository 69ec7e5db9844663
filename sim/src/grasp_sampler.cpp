#include "edgegrasp/sim/grasp_sampler.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <optional>

namespace edgegrasp::sim {

double wrap_half_turn(double angle) {
  double a = std::fmod(angle + 0.5 * std::numbers::pi, std::numbers::pi);
  if (a < 0.0) a += std::numbers::pi;
  return a - 0.5 * std::numbers::pi;
}

namespace {

constexpr double kSampleSpacingPx = 5.0;
constexpr double kPlateThicknessPx = 4.0;
constexpr double kDedupDistancePx = 6.0;
constexpr double kDedupAngleRad = 20.0 * std::numbers::pi / 180.0;

struct Exit {
  double t;
  Vec2 normal;
};

// Where the line p + t*d (starting on the object's boundary at t = 0) leaves the union of the
// parts, walking through overlapping parts; nullopt when p is not on the outer boundary.
std::optional<Exit> exit_of_union(const SceneObject& obj, Vec2 p, Vec2 d) {
  constexpr double kEps = 1e-6;
  std::vector<Chord> chords;
  for (const ConvexPolygon& part : obj.parts) {
    if (auto c = clip_line(part, p, d)) chords.push_back(*c);
  }
  for (const Chord& c : chords) {
    if (c.t_in < -0.5 && c.t_out > 0.0) return std::nullopt;  // p lies inside another part
  }
  Exit exit{0.0, {}};
  bool grew = true;
  while (grew) {
    grew = false;
    for (const Chord& c : chords) {
      if (c.t_in <= exit.t + kEps && c.t_out > exit.t + kEps) {
        exit = {c.t_out, c.normal_out};
        grew = true;
      }
    }
  }
  if (exit.t <= kEps) return std::nullopt;
  return exit;
}

// Length of the object along the line through p in direction d, counted from the first entry.
double chord_length(const SceneObject& obj, Vec2 p, Vec2 d) {
  double lo = 1e300, hi = -1e300;
  for (const ConvexPolygon& part : obj.parts) {
    if (auto c = clip_line(part, p, d)) {
      lo = std::min(lo, c->t_in);
      hi = std::max(hi, c->t_out);
    }
  }
  return hi > lo ? hi - lo : 0.0;
}

bool touches(const SceneObject& obj, const ConvexPolygon& region) {
  return std::any_of(obj.parts.begin(), obj.parts.end(),
                     [&](const ConvexPolygon& part) { return intersects(part, region); });
}

bool inside_image(const std::array<Vec2, 4>& corners, const SceneConfig& config) {
  return std::all_of(corners.begin(), corners.end(), [&](Vec2 c) {
    return c.x >= 0.0 && c.y >= 0.0 && c.x <= config.width - 1.0 && c.y <= config.height - 1.0;
  });
}

std::optional<GraspRect> grasp_from_boundary_point(std::span<const SceneObject> objects,
                                                   std::size_t index, Vec2 p, Vec2 normal,
                                                   const SceneConfig& config) {
  const SceneObject& obj = objects[index];
  const Vec2 d{-normal.x, -normal.y};
  const auto exit = exit_of_union(obj, p, d);
  if (!exit) return std::nullopt;
  // Antipodal: the contact normals at both ends lie within the friction cone of the closing line.
  const double cos_cone = std::cos(config.friction_cone_deg * std::numbers::pi / 180.0);
  if (dot(exit->normal, d) < cos_cone) return std::nullopt;
  const double length = exit->t;
  const double opening = length + 2.0 * config.margin_px;
  if (length < 3.0 || opening > config.max_opening_px) return std::nullopt;

  GraspRect g;
  g.centre = p + (0.5 * length) * d;
  g.width = opening;
  g.height = config.plate_px;
  g.angle = wrap_half_turn(std::atan2(d.y, d.x));
  g.object_id = obj.id;

  // The plates rest on the faces: chords 35 % of a plate off the centre line stay about as long.
  const Vec2 across{-d.y, d.x};
  for (double side : {-1.0, 1.0}) {
    const Vec2 q = g.centre + (side * 0.35 * config.plate_px) * across;
    if (std::abs(chord_length(obj, q, d) - length) > 0.25 * config.plate_px) return std::nullopt;
  }
  const auto corners = g.corners();
  if (!inside_image(corners, config)) return std::nullopt;
  // Plates (just outside the rectangle's short sides) must hit nothing, the object itself included.
  for (double side : {-1.0, 1.0}) {
    const Vec2 plate_centre = g.centre + (side * 0.5 * (opening + kPlateThicknessPx)) * d;
    const auto plate = rotated_rect(plate_centre, kPlateThicknessPx, config.plate_px, g.angle);
    if (!inside_image(plate, config)) return std::nullopt;
    const ConvexPolygon plate_poly = to_polygon(plate);
    for (const SceneObject& other : objects) {
      if (touches(other, plate_poly)) return std::nullopt;
    }
  }
  // The closing region may hold only this object (a neighbour there would be squeezed too).
  const ConvexPolygon rect_poly = to_polygon(corners);
  for (std::size_t k = 0; k < objects.size(); ++k) {
    if (k != index && touches(objects[k], rect_poly)) return std::nullopt;
  }
  return g;
}

}  // namespace

std::vector<GraspRect> sample_grasps(std::span<const SceneObject> objects, std::size_t index,
                                     const SceneConfig& config, Rng& rng) {
  const SceneObject& obj = objects[index];
  std::vector<GraspRect> candidates;
  for (const ConvexPolygon& part : obj.parts) {
    for (std::size_t e = 0; e < part.size(); ++e) {
      const Vec2 a = part[e];
      const Vec2 b = part[(e + 1) % part.size()];
      const Vec2 ab = b - a;
      const double len = std::hypot(ab.x, ab.y);
      if (len < 1e-9) continue;
      const Vec2 normal{ab.y / len, -ab.x / len};
      const double keep_off = std::min(0.5 * config.plate_px, 0.5 * len);
      const double span = len - 2.0 * keep_off;
      const int steps = static_cast<int>(span / kSampleSpacingPx);
      for (int s = -steps / 2; s <= steps / 2; ++s) {
        const double along = 0.5 * len + s * kSampleSpacingPx;
        const Vec2 p = a + (along / len) * ab;
        if (auto g = grasp_from_boundary_point(objects, index, p, normal, config)) {
          candidates.push_back(*g);
        }
      }
    }
  }
  // Shuffle, then keep grasps that differ from every kept one in position or angle.
  for (std::size_t i = candidates.size(); i > 1; --i) {
    const auto j = static_cast<std::size_t>(rng.uniform_int(0, static_cast<int>(i) - 1));
    std::swap(candidates[i - 1], candidates[j]);
  }
  std::vector<GraspRect> kept;
  for (const GraspRect& g : candidates) {
    if (static_cast<int>(kept.size()) >= config.max_grasps_per_object) break;
    const bool distinct = std::all_of(kept.begin(), kept.end(), [&](const GraspRect& k) {
      const double dist = std::hypot(g.centre.x - k.centre.x, g.centre.y - k.centre.y);
      const double dang = std::abs(wrap_half_turn(g.angle - k.angle));
      return dist > kDedupDistancePx || dang > kDedupAngleRad;
    });
    if (distinct) kept.push_back(g);
  }
  return kept;
}

}  // namespace edgegrasp::sim
