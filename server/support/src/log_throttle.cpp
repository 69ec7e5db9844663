#include "edgegrasp/server/support/log_throttle.hpp"

namespace edgegrasp::server::support {

std::optional<std::uint64_t> LogThrottle::admit(Clock::time_point now) {
  const std::lock_guard lock(mutex_);
  if (any_ && now - last_ < interval_) {
    ++pending_;
    ++total_;
    return std::nullopt;
  }
  any_ = true;
  last_ = now;
  return std::exchange(pending_, 0);
}

std::uint64_t LogThrottle::suppressed_total() const {
  const std::lock_guard lock(mutex_);
  return total_;
}

}  // namespace edgegrasp::server::support
