#pragma once
// A Prometheus histogram with fixed upper bounds, safe to observe from any thread.
#include <atomic>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace edgegrasp::server::metrics {

class Histogram {
 public:
  // `upper_bounds` strictly increasing; the +Inf bucket is implicit.
  explicit Histogram(std::vector<double> upper_bounds);
  Histogram(const Histogram&) = delete;
  Histogram& operator=(const Histogram&) = delete;

  void observe(double value);

  struct Snapshot {
    std::vector<double> upper_bounds;
    std::vector<std::uint64_t> cumulative;  // one per bound, then +Inf (== count)
    double sum = 0.0;
    std::uint64_t count = 0;
  };
  [[nodiscard]] Snapshot snapshot() const;

  // Latency buckets in seconds, 1 ms … 5 s (the protocol's frame deadline range).
  static std::vector<double> latency_buckets();
  // Batch-size buckets 1, 2, 4, … 64.
  static std::vector<double> batch_buckets();

 private:
  std::vector<double> bounds_;
  std::vector<std::atomic<std::uint64_t>> counts_;  // per bucket, not cumulative; last = +Inf
  std::atomic<std::uint64_t> sum_micro_{0};         // sum in millionths, so it stays atomic
};

}  // namespace edgegrasp::server::metrics
