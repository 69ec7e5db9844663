#pragma once
// The time source of the HAL. Everything that measures ages, periods or timeouts takes a Clock so
// tests can replace real time with a VirtualClock and advance it instead of sleeping.
#include <chrono>

namespace edgegrasp::hal {

/// Monotonic nanoseconds. Only differences are meaningful; the epoch is the clock's own.
using Duration = std::chrono::nanoseconds;
using TimePoint = std::chrono::time_point<std::chrono::steady_clock, Duration>;

/// Returns the current monotonic time. Never goes backwards.
class Clock {
 public:
  virtual ~Clock() = default;
  virtual TimePoint now() const = 0;
};

/// CLOCK_MONOTONIC (std::chrono::steady_clock).
class SteadyClock final : public Clock {
 public:
  TimePoint now() const override {
    return std::chrono::time_point_cast<Duration>(std::chrono::steady_clock::now());
  }
};

/// A clock that moves only when told to: for tests and deterministic simulation.
class VirtualClock final : public Clock {
 public:
  explicit VirtualClock(TimePoint start = TimePoint{Duration{1'000'000'000}}) : now_(start) {}
  TimePoint now() const override { return now_; }
  /// Moves time forward; a negative step is ignored (the clock is monotonic).
  void advance(Duration step) {
    if (step > Duration::zero()) now_ += step;
  }

 private:
  TimePoint now_;
};

}  // namespace edgegrasp::hal
