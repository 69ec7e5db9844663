#include "edgegrasp/edge_fw/offload/eligibility.hpp"

namespace edgegrasp::edge_fw::offload {

Eligibility evaluate_eligibility(double original_accuracy, double margin,
                                 std::span<const double> accuracy, std::span<const bool> available,
                                 std::span<const double> predicted_s,
                                 std::span<bool> eligible_out) {
  Eligibility out;
  bool any_available = false;
  for (std::size_t i = 0; i < accuracy.size(); ++i) {
    eligible_out[i] = available[i] && accurate_enough(accuracy[i], original_accuracy, margin);
    if (eligible_out[i]) ++out.eligible_count;
    any_available = any_available || available[i];
  }
  bool found = false;
  for (std::size_t i = 0; i < accuracy.size(); ++i) {
    if (any_available && !available[i]) continue;
    const bool better =
        !found || accuracy[i] > accuracy[out.fallback] ||
        (accuracy[i] == accuracy[out.fallback] && predicted_s[i] < predicted_s[out.fallback]);
    if (better) out.fallback = i;
    found = true;
  }
  return out;
}

}  // namespace edgegrasp::edge_fw::offload
