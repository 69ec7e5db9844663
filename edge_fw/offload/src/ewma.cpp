#include "edgegrasp/edge_fw/offload/ewma.hpp"

#include <algorithm>
#include <cmath>

namespace edgegrasp::edge_fw::offload {

Ewma::Ewma(const EwmaConfig& config, double prior) : config_(config), value_(prior) {}

Duration Ewma::age(TimePoint now) const {
  if (count_ == 0) return Duration::max();
  return now > last_ ? now - last_ : Duration::zero();
}

SampleFate Ewma::add(TimePoint now, double sample, Duration spans) {
  if (!std::isfinite(sample) || sample < 0) return SampleFate::kRejected;
  if (!holding(now)) held_side_ = 0;  // an unconfirmed outlier expires
  if (count_ == 0 || age(now) > config_.stale_after || !(config_.outlier_ratio > 1.0) ||
      spans >= config_.half_life) {
    held_side_ = 0;
    apply(now, sample, spans);
    return SampleFate::kApplied;
  }
  // Outlier test on ratios, with zero handled: a sample of 0 against a positive value is "below".
  int side = 0;
  if (sample > value_ * config_.outlier_ratio) side = 1;
  if (sample * config_.outlier_ratio < value_) side = -1;
  if (side == 0) {
    held_side_ = 0;
    apply(now, sample, spans);
    return SampleFate::kApplied;
  }
  ++surprises_;
  if (held_side_ == side) {
    value_ = 0.5 * (held_ + sample);
    last_ = now;
    ++count_;
    held_side_ = 0;
    return SampleFate::kLevelShift;
  }
  held_ = sample;
  held_side_ = side;
  held_at_ = now;
  held_spans_ = spans;
  return SampleFate::kHeld;
}

void Ewma::apply(TimePoint now, double sample, Duration spans) {
  if (count_ == 0) {
    value_ = sample;
  } else {
    const double dt =
        std::max(seconds(now > last_ ? now - last_ : Duration::zero()), seconds(spans));
    const double half_life = seconds(config_.half_life);
    // Old weight halves per half_life of time and per half_life_samples samples.
    double keep = half_life > 0 ? std::exp2(-dt / half_life) : 0.0;
    if (config_.half_life_samples > 0) keep *= std::exp2(-1.0 / config_.half_life_samples);
    value_ = keep * value_ + (1.0 - keep) * sample;
  }
  last_ = now;
  ++count_;
}

}  // namespace edgegrasp::edge_fw::offload
