#include "edgegrasp/link/backoff.hpp"

#include <algorithm>
#include <cmath>

namespace edgegrasp::link {

std::chrono::milliseconds Backoff::next() {
  const double initial = static_cast<double>(policy_.initial.count());
  const double cap = static_cast<double>(policy_.max.count());
  // Past ~60 doublings the power overflows to inf; min() then yields the cap, as intended.
  const double nominal =
      std::min(cap, initial * std::pow(std::max(policy_.multiplier, 1.0), failures_));
  ++failures_;
  std::uniform_real_distribution<double> half(0.5 * nominal, nominal);
  return std::chrono::milliseconds(static_cast<std::int64_t>(std::llround(half(rng_))));
}

}  // namespace edgegrasp::link
