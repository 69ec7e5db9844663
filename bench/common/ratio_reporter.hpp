// A Google Benchmark console reporter that, after the runs, prints each benchmark's throughput as
// a ratio against a named baseline from the same run:
//   ratio: BM_Parse/65536 vs BM_Memcpy/65536 = 0.41x (bytes/s)
// Pairs are given as (candidate-prefix, baseline-prefix); the suffix after the prefix (the args)
// must match. The metric is items_per_second when set, else bytes_per_second, else 1/real time.
#pragma once

#include <benchmark/benchmark.h>

#include <cstdio>
#include <map>
#include <string>
#include <utility>
#include <vector>

namespace edgegrasp::bench {

class RatioReporter : public benchmark::ConsoleReporter {
 public:
  explicit RatioReporter(std::vector<std::pair<std::string, std::string>> pairs)
      : pairs_(std::move(pairs)) {}

  void ReportRuns(const std::vector<Run>& runs) override {
    for (const auto& r : runs) {
      if (r.run_type != Run::RT_Iteration || r.error_occurred) continue;
      std::string metric = "1/time";
      double value = r.GetAdjustedRealTime() > 0 ? 1.0 / r.GetAdjustedRealTime() : 0.0;
      if (auto it = r.counters.find("items_per_second"); it != r.counters.end()) {
        metric = "items/s";
        value = it->second.value;
      } else if (auto jt = r.counters.find("bytes_per_second"); jt != r.counters.end()) {
        metric = "bytes/s";
        value = jt->second.value;
      }
      results_[r.benchmark_name()] = {metric, value};
    }
    ConsoleReporter::ReportRuns(runs);
  }

  void Finalize() override {
    ConsoleReporter::Finalize();
    for (const auto& [cand, base] : pairs_) {
      for (const auto& [name, res] : results_) {
        if (name.rfind(cand, 0) != 0) continue;
        const std::string suffix = name.substr(cand.size());
        auto b = results_.find(base + suffix);
        if (b == results_.end() || b->second.second <= 0) continue;
        std::printf("ratio: %s vs %s = %.3fx (%s)\n", name.c_str(), b->first.c_str(),
                    res.second / b->second.second, res.first.c_str());
      }
    }
    std::fflush(stdout);
  }

 private:
  std::vector<std::pair<std::string, std::string>> pairs_;
  std::map<std::string, std::pair<std::string, double>> results_;
};

}  // namespace edgegrasp::bench
