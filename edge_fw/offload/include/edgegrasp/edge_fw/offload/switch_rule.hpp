#pragma once
// Which option is current, with hysteresis and a minimum dwell:
// - first call: the best eligible option (lowest predicted latency; ties: lower index);
// - the current option became ineligible: switch to the best eligible now;
// - the current prediction exceeds explode_ratio × the best one's (a link that collapsed): switch
//   now, dwell or not;
// - else switch only if the best is predicted better by more than margin (best < (1 − margin) ×
//   current) and the current option has been held for min_dwell;
// - nothing eligible: the given fallback option.
// Near-equal options therefore never alternate: each switch needs a 10 % predicted gain and
// resets the dwell, so flapping would need the predictions to swing by 20 % every dwell.
#include <cstddef>
#include <span>

#include "edgegrasp/edge_fw/offload/decision.hpp"
#include "edgegrasp/edge_fw/offload/option.hpp"

namespace edgegrasp::edge_fw::offload {

struct SwitchConfig {
  double margin = 0.10;
  Duration min_dwell = std::chrono::milliseconds(500);
  double explode_ratio = 2.0;
};

struct SwitchResult {
  std::size_t option = 0;
  Reason reason = Reason::kInitial;
};

class SwitchRule {
 public:
  explicit SwitchRule(const SwitchConfig& config = {}) : config_(config) {}

  /// predicted_s and eligible: one entry per option (the same options every call).
  SwitchResult step(TimePoint now, std::span<const double> predicted_s,
                    std::span<const bool> eligible, std::size_t fallback);

  bool has_current() const { return has_current_; }
  std::size_t current() const { return current_; }
  TimePoint held_since() const { return held_since_; }

 private:
  SwitchResult move_to(TimePoint now, std::size_t option, Reason reason);

  SwitchConfig config_;
  bool has_current_ = false;
  std::size_t current_ = 0;
  TimePoint held_since_{};
};

}  // namespace edgegrasp::edge_fw::offload
