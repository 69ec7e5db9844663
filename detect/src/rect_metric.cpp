#include "edgegrasp/detect/rect_metric.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <numbers>
#include <vector>

namespace edgegrasp::detect {

namespace {

struct P2 {
  double x, y;
};

std::vector<P2> corners(double cx, double cy, double w, double h, double a) {
  const double ux = std::cos(a), uy = std::sin(a);
  const double vx = -uy, vy = ux;
  const double hw = 0.5 * w, hh = 0.5 * h;
  std::vector<P2> c = {{cx - hw * ux - hh * vx, cy - hw * uy - hh * vy},
                       {cx + hw * ux - hh * vx, cy + hw * uy - hh * vy},
                       {cx + hw * ux + hh * vx, cy + hw * uy + hh * vy},
                       {cx - hw * ux + hh * vx, cy - hw * uy + hh * vy}};
  return c;
}

double signed_area(const std::vector<P2>& poly) {
  double s = 0.0;
  for (std::size_t i = 0; i < poly.size(); ++i) {
    const P2& p = poly[i];
    const P2& q = poly[(i + 1) % poly.size()];
    s += p.x * q.y - q.x * p.y;
  }
  return 0.5 * s;
}

// Sutherland-Hodgman: the part of `subject` on the left of the directed edge a->b.
std::vector<P2> clip_left_of(const std::vector<P2>& subject, P2 a, P2 b) {
  std::vector<P2> out;
  auto side = [&](P2 p) { return (b.x - a.x) * (p.y - a.y) - (b.y - a.y) * (p.x - a.x); };
  for (std::size_t i = 0; i < subject.size(); ++i) {
    const P2 p = subject[i];
    const P2 q = subject[(i + 1) % subject.size()];
    const double sp = side(p);
    const double sq = side(q);
    if (sp >= 0.0) out.push_back(p);
    if ((sp >= 0.0) != (sq >= 0.0)) {
      const double t = sp / (sp - sq);
      out.push_back({p.x + t * (q.x - p.x), p.y + t * (q.y - p.y)});
    }
  }
  return out;
}

std::vector<P2> positive(std::vector<P2> poly) {
  if (signed_area(poly) < 0.0) std::reverse(poly.begin(), poly.end());
  return poly;
}

}  // namespace

float angle_distance(float a, float b) {
  double d = std::fmod(static_cast<double>(a) - static_cast<double>(b), std::numbers::pi);
  if (d < 0.0) d += std::numbers::pi;
  return static_cast<float>(std::min(d, std::numbers::pi - d));
}

float rect_jaccard(float cx1, float cy1, float w1, float h1, float a1, float cx2, float cy2,
                   float w2, float h2, float a2) {
  const auto p1 = positive(corners(cx1, cy1, w1, h1, a1));
  const auto p2 = positive(corners(cx2, cy2, w2, h2, a2));
  std::vector<P2> inter = p1;
  for (std::size_t i = 0; i < p2.size() && !inter.empty(); ++i) {
    inter = clip_left_of(inter, p2[i], p2[(i + 1) % p2.size()]);
  }
  const double ai = inter.size() >= 3 ? std::abs(signed_area(inter)) : 0.0;
  const double uni = std::abs(signed_area(p1)) + std::abs(signed_area(p2)) - ai;
  return uni > 0.0 ? static_cast<float>(ai / uni) : 0.0F;
}

bool grasp_correct(const Grasp& g, std::span<const GroundTruth> truths, const MetricParams& m) {
  const float max_angle = m.max_angle_deg * static_cast<float>(std::numbers::pi / 180.0);
  return std::any_of(truths.begin(), truths.end(), [&](const GroundTruth& t) {
    return angle_distance(g.angle, t.angle) <= max_angle &&
           rect_jaccard(g.cx, g.cy, g.width, g.height, g.angle, t.cx, t.cy, t.width, t.height,
                        t.angle) > m.min_jaccard;
  });
}

bool image_top1_correct(std::span<const Grasp> grasps, std::span<const GroundTruth> truths,
                        const MetricParams& m) {
  if (grasps.empty() || truths.empty()) return false;
  const auto best =
      std::max_element(grasps.begin(), grasps.end(),
                       [](const Grasp& a, const Grasp& b) { return a.score < b.score; });
  return grasp_correct(*best, truths, m);
}

bool image_topk_correct(std::span<const Grasp> grasps, std::span<const GroundTruth> truths, int k,
                        const MetricParams& m) {
  if (grasps.empty() || truths.empty() || k <= 0) return false;
  std::vector<const Grasp*> order;
  order.reserve(grasps.size());
  for (const Grasp& g : grasps) order.push_back(&g);
  const auto n = std::min<std::size_t>(static_cast<std::size_t>(k), order.size());
  std::partial_sort(order.begin(), order.begin() + static_cast<std::ptrdiff_t>(n), order.end(),
                    [](const Grasp* a, const Grasp* b) { return a->score > b->score; });
  return std::any_of(order.begin(), order.begin() + static_cast<std::ptrdiff_t>(n),
                     [&](const Grasp* g) { return grasp_correct(*g, truths, m); });
}

std::string_view to_string(Failure f) {
  switch (f) {
    case Failure::kNone:
      return "correct";
    case Failure::kNoGrasp:
      return "no grasp";
    case Failure::kBackground:
      return "on background";
    case Failure::kWrongAngle:
      return "wrong angle";
    case Failure::kSize:
      return "size";
    case Failure::kWrongPosition:
      return "wrong position";
  }
  return "?";
}

Failure classify_top1(std::span<const Grasp> grasps, std::span<const GroundTruth> truths,
                      const std::function<bool(float, float)>& on_object, const MetricParams& m) {
  if (grasps.empty()) return Failure::kNoGrasp;
  const Grasp& g =
      *std::max_element(grasps.begin(), grasps.end(),
                        [](const Grasp& a, const Grasp& b) { return a.score < b.score; });
  if (grasp_correct(g, truths, m)) return Failure::kNone;
  const auto inside_grown = [&](const GroundTruth& t) {
    // g's centre in t's frame, against t's half extents grown by half.
    const float c = std::cos(t.angle), s = std::sin(t.angle);
    const float dx = g.cx - t.cx, dy = g.cy - t.cy;
    const float u = dx * c + dy * s, v = -dx * s + dy * c;
    return std::abs(u) <= 0.75F * t.width && std::abs(v) <= 0.75F * t.height;
  };
  const bool on =
      on_object ? on_object(g.cx, g.cy) : std::any_of(truths.begin(), truths.end(), inside_grown);
  if (!on) return Failure::kBackground;
  const float max_angle = m.max_angle_deg * static_cast<float>(std::numbers::pi / 180.0);
  for (const GroundTruth& t : truths) {
    if (rect_jaccard(g.cx, g.cy, g.width, g.height, t.angle, t.cx, t.cy, t.width, t.height,
                     t.angle) > m.min_jaccard) {
      return Failure::kWrongAngle;
    }
  }
  for (const GroundTruth& t : truths) {
    if (angle_distance(g.angle, t.angle) <= max_angle &&
        rect_jaccard(g.cx, g.cy, t.width, t.height, g.angle, t.cx, t.cy, t.width, t.height,
                     t.angle) > m.min_jaccard) {
      return Failure::kSize;
    }
  }
  return Failure::kWrongPosition;
}

ObjectScore per_object_correct(std::span<const Grasp> grasps, std::span<const GroundTruth> truths,
                               const MetricParams& m) {
  std::map<int, std::vector<GroundTruth>> by_object;
  for (const GroundTruth& t : truths) by_object[t.object_id].push_back(t);
  std::map<int, const Grasp*> best_of;
  for (const Grasp& g : grasps) {
    const GroundTruth* nearest = nullptr;
    float best_d = 0.0F;
    for (const GroundTruth& t : truths) {
      const float d = std::hypot(t.cx - g.cx, t.cy - g.cy);
      if (nearest == nullptr || d < best_d) {
        nearest = &t;
        best_d = d;
      }
    }
    if (nearest == nullptr) break;
    const Grasp*& slot = best_of[nearest->object_id];
    if (slot == nullptr || g.score > slot->score) slot = &g;
  }
  ObjectScore s;
  for (const auto& [id, rects] : by_object) {
    ++s.objects;
    const auto it = best_of.find(id);
    if (it != best_of.end() && grasp_correct(*it->second, rects, m)) ++s.correct;
  }
  return s;
}

}  // namespace edgegrasp::detect
