#include "edgegrasp/sim/geometry.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace edgegrasp::sim {

double signed_area(std::span<const Vec2> poly) {
  double twice = 0.0;
  for (std::size_t i = 0; i < poly.size(); ++i) {
    twice += cross(poly[i], poly[(i + 1) % poly.size()]);
  }
  return 0.5 * twice;
}

void make_positive_orientation(ConvexPolygon& poly) {
  if (signed_area(poly) < 0.0) std::reverse(poly.begin(), poly.end());
}

ConvexPolygon convex_hull(std::vector<Vec2> points) {
  std::sort(points.begin(), points.end(),
            [](Vec2 a, Vec2 b) { return a.x < b.x || (a.x == b.x && a.y < b.y); });
  if (points.size() < 3) return points;
  std::vector<Vec2> hull(2 * points.size());
  std::size_t k = 0;
  for (const Vec2& p : points) {
    while (k >= 2 && cross(hull[k - 1] - hull[k - 2], p - hull[k - 2]) <= 0.0) --k;
    hull[k++] = p;
  }
  const std::size_t lower = k + 1;
  for (auto it = points.rbegin() + 1; it != points.rend(); ++it) {
    while (k >= lower && cross(hull[k - 1] - hull[k - 2], *it - hull[k - 2]) <= 0.0) --k;
    hull[k++] = *it;
  }
  hull.resize(k - 1);
  return hull;
}

Box2 bounds(std::span<const Vec2> poly) {
  Box2 b{std::numeric_limits<double>::max(), std::numeric_limits<double>::max(),
         std::numeric_limits<double>::lowest(), std::numeric_limits<double>::lowest()};
  for (const Vec2& p : poly) {
    b.min_x = std::min(b.min_x, p.x);
    b.min_y = std::min(b.min_y, p.y);
    b.max_x = std::max(b.max_x, p.x);
    b.max_y = std::max(b.max_y, p.y);
  }
  return b;
}

namespace {
// Outward normal of edge i of a positively oriented polygon.
Vec2 edge_normal(const ConvexPolygon& poly, std::size_t i) {
  const Vec2 e = poly[(i + 1) % poly.size()] - poly[i];
  const double len = std::hypot(e.x, e.y);
  return {e.y / len, -e.x / len};
}
}  // namespace

bool contains(const ConvexPolygon& poly, Vec2 p) {
  for (std::size_t i = 0; i < poly.size(); ++i) {
    if (cross(poly[(i + 1) % poly.size()] - poly[i], p - poly[i]) < 0.0) return false;
  }
  return poly.size() >= 3;
}

double signed_distance(const ConvexPolygon& poly, Vec2 p) {
  // Inside: the largest (least negative) plane distance. Outside: distance to the nearest edge
  // segment, which is exact for a convex polygon.
  double max_plane = std::numeric_limits<double>::lowest();
  double min_seg = std::numeric_limits<double>::max();
  for (std::size_t i = 0; i < poly.size(); ++i) {
    const Vec2 a = poly[i];
    const Vec2 b = poly[(i + 1) % poly.size()];
    max_plane = std::max(max_plane, dot(p - a, edge_normal(poly, i)));
    const Vec2 ab = b - a;
    const double t = std::clamp(dot(p - a, ab) / dot(ab, ab), 0.0, 1.0);
    const Vec2 q = a + t * ab;
    min_seg = std::min(min_seg, std::hypot(p.x - q.x, p.y - q.y));
  }
  return max_plane <= 0.0 ? max_plane : min_seg;
}

namespace {
bool separated_by_edges_of(const ConvexPolygon& a, const ConvexPolygon& b) {
  for (std::size_t i = 0; i < a.size(); ++i) {
    const Vec2 n = edge_normal(a, i);
    const double limit = dot(a[i], n);
    bool all_outside = true;
    for (const Vec2& q : b) {
      if (dot(q, n) <= limit) {
        all_outside = false;
        break;
      }
    }
    if (all_outside) return true;
  }
  return false;
}
}  // namespace

bool intersects(const ConvexPolygon& a, const ConvexPolygon& b) {
  return !separated_by_edges_of(a, b) && !separated_by_edges_of(b, a);
}

std::optional<Chord> clip_line(const ConvexPolygon& poly, Vec2 p, Vec2 d) {
  // Cyrus-Beck: intersect the half-planes n_i . (x - v_i) <= 0 along the line.
  Chord c{std::numeric_limits<double>::lowest(), std::numeric_limits<double>::max(), {}, {}};
  for (std::size_t i = 0; i < poly.size(); ++i) {
    const Vec2 n = edge_normal(poly, i);
    const double denom = dot(n, d);
    const double num = -dot(n, p - poly[i]);
    if (std::abs(denom) < 1e-12) {
      if (num < 0.0) return std::nullopt;
      continue;
    }
    const double t = num / denom;
    if (denom < 0.0) {
      if (t > c.t_in) {
        c.t_in = t;
        c.normal_in = n;
      }
    } else if (t < c.t_out) {
      c.t_out = t;
      c.normal_out = n;
    }
  }
  if (c.t_in >= c.t_out) return std::nullopt;
  return c;
}

std::array<Vec2, 4> rotated_rect(Vec2 c, double along, double across, double angle) {
  const Vec2 u{std::cos(angle), std::sin(angle)};
  const Vec2 v{-u.y, u.x};
  const Vec2 hu = (0.5 * along) * u;
  const Vec2 hv = (0.5 * across) * v;
  return {c - hu - hv, c + hu - hv, c + hu + hv, c - hu + hv};
}

ConvexPolygon to_polygon(const std::array<Vec2, 4>& corners) {
  ConvexPolygon poly(corners.begin(), corners.end());
  make_positive_orientation(poly);
  return poly;
}

}  // namespace edgegrasp::sim
