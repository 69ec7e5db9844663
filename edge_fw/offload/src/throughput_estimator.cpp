#include "edgegrasp/edge_fw/offload/throughput_estimator.hpp"

#include <algorithm>
#include <cmath>

namespace edgegrasp::edge_fw::offload {

std::string_view to_string(ThroughputSource source) {
  switch (source) {
    case ThroughputSource::kPrior:
      return "prior";
    case ThroughputSource::kWrite:
      return "write";
    case ThroughputSource::kDelivery:
      return "delivery";
    case ThroughputSource::kDeliveryLowerBound:
      return "delivery_lower_bound";
    case ThroughputSource::kFrameLowerBound:
      return "frame_lower_bound";
  }
  return "unknown";
}

ThroughputEstimator::ThroughputEstimator(const ThroughputConfig& config)
    : config_(config),
      write_s_per_byte_(config.ewma, 1.0 / config.prior_bytes_per_s),
      delivery_s_per_byte_(config.ewma, 1.0 / config.prior_bytes_per_s),
      app_limited_s_per_byte_(config.ewma, 1.0 / config.prior_bytes_per_s) {}

SampleFate ThroughputEstimator::on_write(TimePoint now, const WriteSample& sample) {
  if (sample.bytes == 0 || sample.elapsed <= Duration::zero()) return SampleFate::kRejected;
  if (!sample.drained && sample.elapsed < config_.min_write_duration) return SampleFate::kRejected;
  const double bytes =
      static_cast<double>(sample.bytes) + static_cast<double>(sample.queued_before);
  const SampleFate fate =
      write_s_per_byte_.add(now, seconds(sample.elapsed) / bytes, sample.elapsed);
  note_direct(now, fate);
  return fate;
}

SampleFate ThroughputEstimator::on_write_pending(TimePoint now, std::size_t bytes,
                                                 Duration elapsed) {
  if (bytes == 0 || elapsed < config_.min_write_duration) return SampleFate::kRejected;
  const double s_per_byte = seconds(elapsed) / static_cast<double>(bytes);
  if (s_per_byte <= 1.0 / estimate(now).bytes_per_s) return SampleFate::kRejected;
  const SampleFate fate = write_s_per_byte_.add(now, s_per_byte, elapsed);
  note_direct(now, fate);
  return fate;
}

void ThroughputEstimator::note_direct(TimePoint now, SampleFate fate) {
  if (fate == SampleFate::kRejected) return;
  last_direct_ = now;
  has_direct_ = true;
}

void ThroughputEstimator::on_transfer_bound(TimePoint now, std::size_t bytes,
                                            Duration max_transfer) {
  if (bytes == 0 || max_transfer < config_.min_write_duration) return;
  bound_s_per_byte_ = seconds(max_transfer) / static_cast<double>(bytes);
  bound_at_ = now;
  has_bound_ = true;
}

SampleFate ThroughputEstimator::on_delivery_rate(TimePoint now, double bytes_per_s,
                                                 bool app_limited) {
  if (!std::isfinite(bytes_per_s) || !(bytes_per_s > 0)) return SampleFate::kRejected;
  if (app_limited) return app_limited_s_per_byte_.add(now, 1.0 / bytes_per_s);
  const SampleFate fate = delivery_s_per_byte_.add(now, 1.0 / bytes_per_s);
  note_direct(now, fate);
  return fate;
}

ThroughputEstimate ThroughputEstimator::estimate(TimePoint now) const {
  ThroughputEstimate out;
  double s_per_byte = 1.0 / config_.prior_bytes_per_s;
  if (delivery_s_per_byte_.fresh(now, config_.delivery_fresh_for)) {
    s_per_byte = delivery_s_per_byte_.value();
    out.source = ThroughputSource::kDelivery;
  } else if (write_s_per_byte_.has_samples() &&
             write_s_per_byte_.age(now) <= delivery_s_per_byte_.age(now)) {
    s_per_byte = write_s_per_byte_.value();
    out.source = ThroughputSource::kWrite;
  } else if (delivery_s_per_byte_.has_samples()) {  // stale, but newer than any write sample
    s_per_byte = delivery_s_per_byte_.value();
    out.source = ThroughputSource::kDelivery;
  }
  if (app_limited_s_per_byte_.fresh(now, config_.delivery_fresh_for) &&
      app_limited_s_per_byte_.value() < s_per_byte) {
    s_per_byte = app_limited_s_per_byte_.value();
    out.source = ThroughputSource::kDeliveryLowerBound;
  }
  const bool bound_fresh = has_bound_ && now - bound_at_ <= config_.delivery_fresh_for;
  if (bound_fresh && (!has_direct_ || bound_at_ > last_direct_) && bound_s_per_byte_ < s_per_byte) {
    s_per_byte = bound_s_per_byte_;
    out.source = ThroughputSource::kFrameLowerBound;
  }
  const double rate = s_per_byte > 0 ? 1.0 / s_per_byte : config_.max_bytes_per_s;
  out.bytes_per_s = std::clamp(rate, config_.min_bytes_per_s, config_.max_bytes_per_s);
  return out;
}

}  // namespace edgegrasp::edge_fw::offload
