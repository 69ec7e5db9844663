#include "edgegrasp/edge_fw/offload/probe_scheduler.hpp"

namespace edgegrasp::edge_fw::offload {

std::optional<std::size_t> ProbeScheduler::pick(TimePoint now, std::size_t current,
                                                std::span<const double> predicted_s,
                                                std::span<const bool> eligible,
                                                bool link_quiet) const {
  if (config_.period <= Duration::zero()) return std::nullopt;
  if (confirm_ && *confirm_ < eligible.size() && *confirm_ != current && eligible[*confirm_]) {
    return confirm_;
  }
  if (!link_quiet) return std::nullopt;
  const double limit = config_.max_ratio * predicted_s[current];
  std::size_t candidates = 0;
  std::optional<std::size_t> oldest;
  for (std::size_t i = 0; i < eligible.size(); ++i) {
    if (i == current || !eligible[i] || predicted_s[i] > limit) continue;
    ++candidates;
    if (used_[i] && now - last_used_[i] < config_.period) continue;
    const bool older = !oldest || (!used_[i] && used_[*oldest]) ||
                       (used_[i] && used_[*oldest] && last_used_[i] < last_used_[*oldest]);
    if (older) oldest = i;
  }
  if (!oldest) return std::nullopt;
  const Duration spacing = config_.period / static_cast<Duration::rep>(candidates);
  if (probed_ &&
      (now - last_probe_ < spacing || frames_since_probe_ < config_.min_frames_between)) {
    return std::nullopt;
  }
  return oldest;
}

void ProbeScheduler::record(TimePoint now, std::size_t option, bool probe) {
  if (option >= kMaxOptions) return;
  last_used_[option] = now;
  used_[option] = true;
  if (probe) {
    last_probe_ = now;
    probed_ = true;
    frames_since_probe_ = 0;
  } else if (frames_since_probe_ < UINT32_MAX) {
    ++frames_since_probe_;
  }
  if (confirm_ == option) confirm_.reset();
}

void ProbeScheduler::request_confirm(std::size_t option) {
  if (option < kMaxOptions) confirm_ = option;
}

}  // namespace edgegrasp::edge_fw::offload
