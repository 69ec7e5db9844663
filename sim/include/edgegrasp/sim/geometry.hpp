#pragma once
// 2-D geometry in image pixels (x right, y down) for shapes, shadows and grasp checks.
#include <array>
#include <optional>
#include <span>
#include <vector>

namespace edgegrasp::sim {

struct Vec2 {
  double x = 0.0;
  double y = 0.0;
};
inline Vec2 operator+(Vec2 a, Vec2 b) {
  return {a.x + b.x, a.y + b.y};
}
inline Vec2 operator-(Vec2 a, Vec2 b) {
  return {a.x - b.x, a.y - b.y};
}
inline Vec2 operator*(double s, Vec2 a) {
  return {s * a.x, s * a.y};
}
inline double dot(Vec2 a, Vec2 b) {
  return a.x * b.x + a.y * b.y;
}
inline double cross(Vec2 a, Vec2 b) {
  return a.x * b.y - a.y * b.x;
}

// A convex polygon with counter-clockwise vertices in a y-up sense, i.e. the signed area computed
// with cross() is positive. Every shape is a union of such parts.
using ConvexPolygon = std::vector<Vec2>;

struct Box2 {
  double min_x, min_y, max_x, max_y;
};

// Reorders the vertices so that the signed area is positive (see ConvexPolygon).
void make_positive_orientation(ConvexPolygon& poly);
// Convex hull (Andrew's monotone chain), positive orientation.
ConvexPolygon convex_hull(std::vector<Vec2> points);
double signed_area(std::span<const Vec2> poly);
Box2 bounds(std::span<const Vec2> poly);
bool contains(const ConvexPolygon& poly, Vec2 p);
// Signed distance from p to the polygon's boundary: negative inside, positive outside.
double signed_distance(const ConvexPolygon& poly, Vec2 p);
// Separating-axis test for two convex polygons (touching counts as intersecting).
bool intersects(const ConvexPolygon& a, const ConvexPolygon& b);

// Part of the line p + t*d (t in [t_in, t_out]) inside a convex polygon, with the outward normals
// of the edges where the line enters and leaves.
struct Chord {
  double t_in, t_out;
  Vec2 normal_in, normal_out;
};
std::optional<Chord> clip_line(const ConvexPolygon& poly, Vec2 p, Vec2 d);

// The rectangle centred at c with side `along` in direction (cos a, sin a) and side `across`.
std::array<Vec2, 4> rotated_rect(Vec2 c, double along, double across, double angle);
ConvexPolygon to_polygon(const std::array<Vec2, 4>& corners);

}  // namespace edgegrasp::sim
