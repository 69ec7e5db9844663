#pragma once
// At most one log line per interval for one repeated event; the lines it holds back are counted
// and reported with the next one it lets through. Thread-safe.
//
//   static LogThrottle t(1s);
//   if (auto suppressed = t.admit()) spdlog::warn("accept: {} ({} more suppressed)", e,
//   *suppressed);
#include <chrono>
#include <cstdint>
#include <mutex>
#include <optional>
#include <utility>

namespace edgegrasp::server::support {

class LogThrottle {
 public:
  using Clock = std::chrono::steady_clock;
  explicit LogThrottle(std::chrono::milliseconds interval) : interval_(interval) {}

  // The number of events suppressed since the last admitted one when this one may be logged,
  // nullopt when it is to be suppressed (and counted).
  [[nodiscard]] std::optional<std::uint64_t> admit(Clock::time_point now = Clock::now());
  [[nodiscard]] std::uint64_t suppressed_total() const;

 private:
  const std::chrono::milliseconds interval_;
  mutable std::mutex mutex_;
  bool any_ = false;
  Clock::time_point last_{};
  std::uint64_t pending_ = 0;
  std::uint64_t total_ = 0;
};

}  // namespace edgegrasp::server::support
