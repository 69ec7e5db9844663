#pragma once
// What the selector decided for one frame, with every input and prediction it used, so a log
// line explains the choice and the frame's result can be fed back against the same estimates.
#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>

#include "edgegrasp/edge_fw/offload/latency_model.hpp"
#include "edgegrasp/edge_fw/offload/option.hpp"
#include "edgegrasp/edge_fw/offload/throughput_estimator.hpp"

namespace edgegrasp::edge_fw::offload {

enum class Reason : std::uint8_t {
  kInitial,           ///< the first decision: the best eligible option
  kHold,              ///< stayed on the current option
  kSwitchBetter,      ///< an alternative beat the current one by the margin, after the dwell
  kSwitchIneligible,  ///< the current option became ineligible (link down, marked unavailable)
  kSwitchExploded,    ///< the current prediction exceeded explode_ratio × the best: no dwell
  kProbe,             ///< this frame refreshes a non-current option; the current one is unchanged
  kFallback,          ///< no option is eligible: the most accurate available one
};

/// "initial", "hold", "switch_better", "switch_ineligible", "switch_exploded", "probe",
/// "fallback".
std::string_view to_string(Reason reason);

/// One option as the decision saw it.
struct OptionEstimate {
  std::string_view name;  ///< views the selector's storage: valid while the selector lives
  Scheme scheme = Scheme::kLatent;
  bool eligible = false;
  double accuracy = 0;
  double bytes = 0;             ///< expected payload bytes
  double edge_compute_s = 0;    ///< estimate
  double server_compute_s = 0;  ///< estimate (0 for LOCAL)
  double predicted_s = 0;       ///< the latency model's prediction
  /// The transfer time the prediction used: bytes / throughput, or the option's own recent
  /// frames' transfer time when that is longer (a token bucket carries small frames at line rate
  /// and big ones at the sustained rate: one throughput cannot say both).
  double transfer_s = 0;
};

struct Decision {
  std::uint64_t seq = 0;    ///< 1, 2, ... per decision of one selector
  std::size_t option = 0;   ///< where this frame goes
  std::size_t current = 0;  ///< the selector's current choice (differs from option on a probe)
  Reason reason = Reason::kInitial;
  bool probe = false;
  bool link_up = true;
  double throughput_bytes_per_s = 0;
  ThroughputSource throughput_source = ThroughputSource::kPrior;
  double rtt_s = 0;
  Coefficients theta{};  ///< the latency model's coefficients
  bool model_fitted = false;
  /// The link estimators' surprise count at decision time (not logged): a frame whose estimates
  /// were overtaken by a surprise before it finished does not train the latency model.
  std::uint32_t link_epoch = 0;
  std::size_t option_count = 0;
  std::array<OptionEstimate, kMaxOptions> options{};

  std::span<const OptionEstimate> estimates() const { return {options.data(), option_count}; }
  const OptionEstimate& chosen() const { return options[option]; }
};

}  // namespace edgegrasp::edge_fw::offload
