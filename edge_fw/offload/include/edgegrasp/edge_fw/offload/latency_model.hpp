#pragma once
// The end-to-end latency of one frame as a linear model of the estimates at send time:
//
//   latency ≈ θ0·net + θ1·(bytes / throughput) + θ2·rtt + θ3·edge_compute + θ4·server_compute
//
// with net = 1 for options that send (0 for LOCAL, whose only term is its edge compute). One set
// of coefficients for every option: each option differs by its features, so an observation on
// one option also calibrates the others (a probe refines the shared θ, not only its option).
//
// The physical prior θ = [0, 1, 1, 1, 1] (no overhead; transfer, one RTT, both computes at face
// value) is used until min_observations frames were observed. Then θ is refit on every observation
// by weighted ridge least squares toward the prior over a bounded window whose weights halve every
// half_life (so it tracks change), and clamped to [min, max] per coefficient:
//
//   minimize Σ wᵢ (yᵢ − θ·xᵢ)² + Σⱼ λⱼ (θⱼ − priorⱼ)²,  λⱼ = prior_strengthⱼ · sⱼ²
//
// where sⱼ² is feature j's weighted mean square (floored at scale_floorⱼ²): prior_strengthⱼ is
// the number of "typical" pseudo-observations that hold θⱼ at its prior. Directions the data do
// not span (one option only, collinear features) therefore stay at the prior, and with the
// defaults a constant offset seen on one option is mostly absorbed by θ0 (cheap, 0.5) rather than
// by scaling the transfer or compute terms (dear, 4), which would misprice every other option.
// An observation further than max_residual_ratio from the current prediction is clipped to it
// before it enters the window (one stalled frame must not bend θ).
#include <array>
#include <cstddef>
#include <vector>

#include "edgegrasp/edge_fw/offload/option.hpp"

namespace edgegrasp::edge_fw::offload {

inline constexpr std::size_t kFeatureCount = 5;
/// [net (0/1), bytes/throughput s, rtt s, edge compute s, server compute s].
using Features = std::array<double, kFeatureCount>;
/// θ in the order of Features; θ0 in seconds, the others dimensionless.
using Coefficients = std::array<double, kFeatureCount>;

/// The features of one option under the given estimates (LOCAL: everything but edge is 0).
Features make_features(Scheme scheme, double bytes, double bytes_per_s, double rtt_s,
                       double edge_compute_s, double server_compute_s);
/// The same from a transfer time already known (the selector's per-option transfer_s).
Features transfer_features(Scheme scheme, double transfer_s, double rtt_s, double edge_compute_s,
                           double server_compute_s);

struct LatencyModelConfig {
  Coefficients prior{0.0, 1.0, 1.0, 1.0, 1.0};
  Coefficients prior_strength{0.5, 4.0, 4.0, 16.0, 16.0};
  Coefficients scale_floor{1.0, 1e-3, 1e-3, 1e-3, 1e-3};
  Coefficients min{0.0, 0.5, 0.5, 0.5, 0.5};
  Coefficients max{1.0, 2.0, 2.0, 2.0, 2.0};
  std::size_t window = 64;  ///< observations kept (about 3 s at 20 frames/s)
  Duration half_life = std::chrono::seconds(5);
  std::size_t min_observations = 8;
  double max_residual_ratio = 1.5;
  double max_prediction_s = 1000.0;  ///< predictions are clamped to [0, this]
};

class LatencyModel {
 public:
  /// Allocates the window once; nothing allocates afterwards.
  explicit LatencyModel(const LatencyModelConfig& config = {});

  /// One completed frame: its features at send time and its measured end-to-end latency.
  /// Ignores a non-finite feature or latency, or a negative latency.
  void observe(TimePoint now, const Features& x, double latency_s);

  /// θ·x clamped to [0, max_prediction_s]; never NaN.
  double predict(const Features& x) const;

  const Coefficients& coefficients() const { return theta_; }
  std::size_t observations() const { return size_; }
  /// False while the prior is in use.
  bool fitted() const { return fitted_; }

 private:
  struct Observation {
    TimePoint at;
    Features x;
    double y;
  };
  void refit(TimePoint now);

  LatencyModelConfig config_;
  Coefficients theta_;
  bool fitted_ = false;
  std::vector<Observation> window_;
  std::size_t next_ = 0;
  std::size_t size_ = 0;
};

}  // namespace edgegrasp::edge_fw::offload
