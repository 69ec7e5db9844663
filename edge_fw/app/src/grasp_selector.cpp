#include "edgegrasp/edge_fw/app/grasp_selector.hpp"

#include <algorithm>
#include <cmath>

namespace edgegrasp::edge_fw::app {

std::string_view to_string(Refusal r) {
  switch (r) {
    case Refusal::kNone:
      return "none";
    case Refusal::kNoGrasps:
      return "no_grasps";
    case Refusal::kStale:
      return "stale";
    case Refusal::kNotFinite:
      return "not_finite";
    case Refusal::kLowScore:
      return "low_score";
    case Refusal::kOutOfRange:
      return "out_of_range";
  }
  return "unknown";
}

namespace {

bool finite(const protocol::Grasp& g) {
  return std::isfinite(g.cx) && std::isfinite(g.cy) && std::isfinite(g.width) &&
         std::isfinite(g.height) && std::isfinite(g.angle) && std::isfinite(g.score);
}

}  // namespace

Selection select_grasp(std::span<const protocol::Grasp> grasps, std::chrono::nanoseconds age,
                       const SelectorLimits& limits, const OpeningMm& opening_mm) {
  Selection s;
  if (grasps.empty()) {
    s.refusal = Refusal::kNoGrasps;
    return s;
  }
  // A negative age is a frame from the future: a clock error, never acted on.
  if (age < std::chrono::nanoseconds::zero() || age > limits.max_age) {
    s.refusal = Refusal::kStale;
    return s;
  }
  // Refusals rank by how far a candidate got (the enum's order: not finite < low score < out of
  // range); the furthest one explains the frame.
  Refusal furthest = Refusal::kNotFinite;
  auto note = [&furthest](Refusal r) { furthest = std::max(furthest, r); };
  // The server sends best first, but the gate does not rely on it: the highest score wins.
  std::optional<std::size_t> best;
  double best_score = -1.0, best_opening = 0.0;
  for (std::size_t i = 0; i < grasps.size(); ++i) {
    const auto& g = grasps[i];
    if (!finite(g) || g.width < 0.0F) {
      note(Refusal::kNotFinite);
      continue;
    }
    if (static_cast<double>(g.score) < limits.min_score) {
      note(Refusal::kLowScore);
      continue;
    }
    const auto mm = opening_mm(g);
    if (!mm || !std::isfinite(*mm) || *mm < limits.min_opening_mm || *mm > limits.max_opening_mm) {
      note(mm && !std::isfinite(*mm) ? Refusal::kNotFinite : Refusal::kOutOfRange);
      continue;
    }
    if (static_cast<double>(g.score) > best_score) {
      best = i;
      best_score = static_cast<double>(g.score);
      best_opening = *mm;
    }
  }
  if (!best) {
    s.refusal = furthest;
    return s;
  }
  s.index = best;
  s.opening_mm = best_opening;
  return s;
}

}  // namespace edgegrasp::edge_fw::app
