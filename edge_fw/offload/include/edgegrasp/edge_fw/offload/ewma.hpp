#pragma once
// A robust exponentially weighted moving average for irregularly timed samples of one positive
// quantity (a transfer time per byte, an RTT, a compute time).
//
// Weight: a sample arriving dt after the previous one gets alpha = 1 − 2^(−dt/half_life) (and,
// when half_life_samples > 0, the old value also loses half its weight every that many samples).
// So the estimate means "the last half_life or so" whatever the sample rate, and the first sample
// after an idle period replaces a stale value almost entirely (dt ≫ half_life gives alpha → 1).
//
// A sample may say how long a span of time it already averages (a write that took 1.9 s): that
// span then counts as dt if it is longer, and a sample spanning at least half_life is no spike
// and is never held.
//
// Outliers: a sample beyond ×/÷ outlier_ratio of the estimate is held, not applied. If the next
// sample is also beyond the ratio on the same side, the two are a level shift: the estimate jumps
// to their mean (so a real change costs one extra sample, a lone spike costs nothing). A held
// sample no second one follows within half_life + 2 × its span is dropped as a spike (a source
// that went quiet, like writes that became too short to measure, must not keep the estimator
// "unsure" forever; a sample spanning 480 ms cannot be followed sooner than ~480 ms).
// After stale_after without any sample the estimate is not trusted to judge outliers and the next
// sample is taken as it is.
#include <cstdint>

#include "edgegrasp/edge_fw/offload/option.hpp"

namespace edgegrasp::edge_fw::offload {

struct EwmaConfig {
  Duration half_life = std::chrono::milliseconds(500);
  double half_life_samples = 0;  ///< 0: time only
  double outlier_ratio = 4.0;    ///< > 1; +inf disables outlier handling
  Duration stale_after = std::chrono::seconds(2);
};

/// What add() did with a sample.
enum class SampleFate : std::uint8_t {
  kApplied,     ///< mixed into the estimate (or the first sample: taken as the estimate)
  kHeld,        ///< an outlier, held until the next sample confirms or refutes it
  kLevelShift,  ///< the second outlier on the same side: the estimate jumped to the new level
  kRejected,    ///< not finite or negative: ignored
};

class Ewma {
 public:
  /// `prior` is value() until the first sample.
  Ewma(const EwmaConfig& config, double prior);

  /// `spans`: the time the sample itself averages over (zero: an instant).
  SampleFate add(TimePoint now, double sample, Duration spans = Duration::zero());

  double value() const { return value_; }
  bool has_samples() const { return count_ > 0; }
  std::uint32_t count() const { return count_; }
  /// True while an outlier is held (for at most half_life + 2 × its span): the next sample will
  /// tell a spike from a change.
  bool holding(TimePoint now) const {
    return held_side_ != 0 && now - held_at_ <= config_.half_life + 2 * held_spans_;
  }
  /// Held outliers and level shifts so far: the estimate was (or may be) wrong.
  std::uint32_t surprises() const { return surprises_; }
  /// Time since the last applied sample; Duration::max() if none.
  Duration age(TimePoint now) const;
  /// True when a sample was applied within `window` of now.
  bool fresh(TimePoint now, Duration window) const { return has_samples() && age(now) <= window; }

 private:
  void apply(TimePoint now, double sample, Duration spans);

  EwmaConfig config_;
  double value_;
  std::uint32_t count_ = 0;
  std::uint32_t surprises_ = 0;
  TimePoint last_{};
  double held_ = 0;  ///< the held outlier's value; held_side_ says which side it fell on
  int held_side_ = 0;
  TimePoint held_at_{};
  Duration held_spans_{};
};

}  // namespace edgegrasp::edge_fw::offload
