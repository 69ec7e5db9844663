#pragma once
// Reconnect delays: exponential growth with "equal jitter" (half fixed, half random), so a fleet
// that lost its server at the same instant does not come back in lock-step, while each robot
// still waits at least half the nominal delay (no hammering a server that is restarting).
#include <chrono>
#include <cstdint>
#include <random>

namespace edgegrasp::link {

struct BackoffPolicy {
  std::chrono::milliseconds initial{100};
  std::chrono::milliseconds max{5000};
  double multiplier = 2.0;  // > 1
};

class Backoff {
 public:
  Backoff(BackoffPolicy policy, std::uint64_t seed) : policy_(policy), rng_(seed) {}

  // The delay before the next attempt: nominal = min(max, initial * multiplier^failures), drawn
  // uniformly in [nominal / 2, nominal]. Each call counts one more failure.
  std::chrono::milliseconds next();
  // A connection succeeded: the next failure starts again from `initial`.
  void reset() { failures_ = 0; }
  std::uint32_t failures() const { return failures_; }

 private:
  BackoffPolicy policy_;
  std::mt19937_64 rng_;
  std::uint32_t failures_ = 0;
};

}  // namespace edgegrasp::link
