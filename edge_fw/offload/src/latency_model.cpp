#include "edgegrasp/edge_fw/offload/latency_model.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <algorithm>
#include <cmath>

namespace edgegrasp::edge_fw::offload {
namespace {

using Matrix =
    Eigen::Matrix<double, static_cast<int>(kFeatureCount), static_cast<int>(kFeatureCount)>;
using Vector = Eigen::Matrix<double, static_cast<int>(kFeatureCount), 1>;

bool all_finite(const Features& x) {
  return std::all_of(x.begin(), x.end(), [](double v) { return std::isfinite(v); });
}

double dot(const Coefficients& theta, const Features& x) {
  double sum = 0;
  for (std::size_t j = 0; j < kFeatureCount; ++j) sum += theta[j] * x[j];
  return sum;
}

}  // namespace

Features make_features(Scheme scheme, double bytes, double bytes_per_s, double rtt_s,
                       double edge_compute_s, double server_compute_s) {
  return transfer_features(scheme, bytes_per_s > 0 ? bytes / bytes_per_s : HUGE_VAL, rtt_s,
                           edge_compute_s, server_compute_s);
}

Features transfer_features(Scheme scheme, double transfer_s, double rtt_s, double edge_compute_s,
                           double server_compute_s) {
  if (!uses_network(scheme)) return {0.0, 0.0, 0.0, edge_compute_s, 0.0};
  return {1.0, transfer_s, rtt_s, edge_compute_s, server_compute_s};
}

LatencyModel::LatencyModel(const LatencyModelConfig& config)
    : config_(config), theta_(config.prior), window_(std::max<std::size_t>(config.window, 1)) {}

double LatencyModel::predict(const Features& x) const {
  const double y = dot(theta_, x);
  if (std::isnan(y)) return config_.max_prediction_s;
  return std::clamp(y, 0.0, config_.max_prediction_s);
}

void LatencyModel::observe(TimePoint now, const Features& x, double latency_s) {
  if (!all_finite(x) || !std::isfinite(latency_s) || latency_s < 0) return;
  double y = latency_s;
  const double predicted = predict(x);
  if (predicted > 0 && config_.max_residual_ratio > 1) {
    y = std::clamp(y, predicted / config_.max_residual_ratio,
                   predicted * config_.max_residual_ratio);
  }
  window_[next_] = Observation{now, x, y};
  next_ = (next_ + 1) % window_.size();
  size_ = std::min(size_ + 1, window_.size());
  refit(now);
}

void LatencyModel::refit(TimePoint now) {
  if (size_ < config_.min_observations) {
    theta_ = config_.prior;
    fitted_ = false;
    return;
  }
  const double half_life = seconds(config_.half_life);
  Matrix a = Matrix::Zero();
  Vector b = Vector::Zero();
  Vector mean_square = Vector::Zero();
  double weight_sum = 0;
  for (std::size_t i = 0; i < size_; ++i) {
    const Observation& o = window_[i];
    const double age = seconds(now > o.at ? now - o.at : Duration::zero());
    const double w = half_life > 0 ? std::exp2(-age / half_life) : 1.0;
    const Vector x = Eigen::Map<const Vector>(o.x.data());
    a.noalias() += w * x * x.transpose();
    b.noalias() += w * o.y * x;
    mean_square += w * x.cwiseAbs2();
    weight_sum += w;
  }
  mean_square /= weight_sum;
  for (std::size_t j = 0; j < kFeatureCount; ++j) {
    const auto k = static_cast<Eigen::Index>(j);
    const double scale2 = std::max(mean_square(k), config_.scale_floor[j] * config_.scale_floor[j]);
    const double lambda = config_.prior_strength[j] * scale2;
    a(k, k) += lambda;
    b(k) += lambda * config_.prior[j];
  }
  const Eigen::LDLT<Matrix> ldlt(a);
  const Vector theta = ldlt.solve(b);
  if (ldlt.info() != Eigen::Success || !theta.allFinite()) return;  // keep the last good θ
  for (std::size_t j = 0; j < kFeatureCount; ++j) {
    theta_[j] = std::clamp(theta(static_cast<Eigen::Index>(j)), config_.min[j], config_.max[j]);
  }
  fitted_ = true;
}

}  // namespace edgegrasp::edge_fw::offload
