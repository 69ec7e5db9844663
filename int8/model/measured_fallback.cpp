#include "edgegrasp/int8/model/measured_fallback.hpp"

#include <algorithm>
#include <cmath>

namespace edgegrasp::int8::model {

bool MeasuredFallback::next_on_workers() const noexcept {
  if (frames_ < kTrialFrames) return frames_ % 2 == 0;
  return frames_ == next_retry_ ? !workers_faster() : workers_faster();
}

void MeasuredFallback::record(bool on_workers, double ns) noexcept {
  const bool retry = frames_ >= kTrialFrames && frames_ == next_retry_;
  double& mean = mean_ns_[on_workers ? 1 : 0];
  if (mean == 0.0) {
    mean = ns;
  } else {
    const double weight = retry ? 0.5 : 0.125;
    mean += (std::min(ns, 2 * mean) - mean) * weight;
  }
  ++frames_;
  if (frames_ == kTrialFrames || retry) plan_retry();
}

// The gap (in frames) after which one re-try frame costs at most 1/32 of the faster mode's time
// per frame: (slow − fast) / gap ≤ fast / 32.
void MeasuredFallback::plan_retry() noexcept {
  const double fast = std::min(mean_ns_[0], mean_ns_[1]);
  const double slow = std::max(mean_ns_[0], mean_ns_[1]);
  double gap = static_cast<double>(kMinRetryGap);
  if (fast > 0.0) gap = std::ceil(gap * (slow - fast) / fast);
  gap = std::clamp(gap, static_cast<double>(kMinRetryGap), static_cast<double>(kMaxRetryGap));
  next_retry_ = frames_ - 1 + static_cast<std::uint64_t>(gap);
}

}  // namespace edgegrasp::int8::model
