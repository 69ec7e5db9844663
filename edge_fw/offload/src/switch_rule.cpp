#include "edgegrasp/edge_fw/offload/switch_rule.hpp"

namespace edgegrasp::edge_fw::offload {

SwitchResult SwitchRule::move_to(TimePoint now, std::size_t option, Reason reason) {
  if (!has_current_ || option != current_) held_since_ = now;
  has_current_ = true;
  current_ = option;
  return {option, reason};
}

SwitchResult SwitchRule::step(TimePoint now, std::span<const double> predicted_s,
                              std::span<const bool> eligible, std::size_t fallback) {
  bool found = false;
  std::size_t best = 0;
  for (std::size_t i = 0; i < predicted_s.size(); ++i) {
    if (eligible[i] && (!found || predicted_s[i] < predicted_s[best])) {
      best = i;
      found = true;
    }
  }
  if (!found) return move_to(now, fallback, Reason::kFallback);
  if (!has_current_) return move_to(now, best, Reason::kInitial);
  if (!eligible[current_]) return move_to(now, best, Reason::kSwitchIneligible);
  if (best == current_) return {current_, Reason::kHold};

  const double current = predicted_s[current_];
  const double alternative = predicted_s[best];
  if (current > alternative && current > config_.explode_ratio * alternative) {
    return move_to(now, best, Reason::kSwitchExploded);
  }
  const bool dwelt = now - held_since_ >= config_.min_dwell;
  if (dwelt && alternative < (1.0 - config_.margin) * current) {
    return move_to(now, best, Reason::kSwitchBetter);
  }
  return {current_, Reason::kHold};
}

}  // namespace edgegrasp::edge_fw::offload
