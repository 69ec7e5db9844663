#pragma once
// The minimum-accuracy constraint: an option is eligible when it is available now and its grasp
// accuracy is within margin of the original image's (accuracy ≥ original − margin). If none is,
// the fallback is the most accurate available option (ties: the lower predicted latency, then the
// lower index); if nothing is available at all, the most accurate configured option.
#include <cstddef>
#include <span>

namespace edgegrasp::edge_fw::offload {

constexpr bool accurate_enough(double accuracy, double original_accuracy, double margin) {
  return accuracy >= original_accuracy - margin;
}

struct Eligibility {
  std::size_t eligible_count = 0;
  std::size_t fallback = 0;  ///< meaningful when eligible_count == 0
};

/// Fills eligible_out (one entry per option; all spans the same length, at least one option).
Eligibility evaluate_eligibility(double original_accuracy, double margin,
                                 std::span<const double> accuracy, std::span<const bool> available,
                                 std::span<const double> predicted_s, std::span<bool> eligible_out);

}  // namespace edgegrasp::edge_fw::offload
