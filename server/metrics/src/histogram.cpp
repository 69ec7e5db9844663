#include "edgegrasp/server/metrics/histogram.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace edgegrasp::server::metrics {

Histogram::Histogram(std::vector<double> upper_bounds)
    : bounds_(std::move(upper_bounds)), counts_(bounds_.size() + 1) {
  if (!std::is_sorted(bounds_.begin(), bounds_.end()) ||
      std::adjacent_find(bounds_.begin(), bounds_.end()) != bounds_.end()) {
    throw std::invalid_argument("histogram bounds must be strictly increasing");
  }
}

void Histogram::observe(double value) {
  const auto it = std::lower_bound(bounds_.begin(), bounds_.end(), value);
  const auto index = static_cast<std::size_t>(it - bounds_.begin());
  counts_[index].fetch_add(1, std::memory_order_relaxed);
  // Millionths: a latency in seconds keeps microsecond resolution; 2^64 µs is 584 000 years.
  const double micro = std::max(0.0, value) * 1e6;
  sum_micro_.fetch_add(static_cast<std::uint64_t>(std::llround(micro)), std::memory_order_relaxed);
}

Histogram::Snapshot Histogram::snapshot() const {
  Snapshot s;
  s.upper_bounds = bounds_;
  s.cumulative.reserve(counts_.size());
  std::uint64_t running = 0;
  for (const auto& c : counts_) {
    running += c.load(std::memory_order_relaxed);
    s.cumulative.push_back(running);
  }
  s.count = running;
  s.sum = static_cast<double>(sum_micro_.load(std::memory_order_relaxed)) * 1e-6;
  return s;
}

std::vector<double> Histogram::latency_buckets() {
  return {0.001, 0.0025, 0.005, 0.01, 0.02, 0.035, 0.05, 0.075, 0.1,
          0.15,  0.2,    0.3,   0.5,  0.75, 1.0,   2.0,  5.0};
}

std::vector<double> Histogram::batch_buckets() {
  return {1, 2, 4, 8, 16, 32, 64};
}

}  // namespace edgegrasp::server::metrics
