#include "edgegrasp/edge_fw/offload/selector.hpp"

#include <array>
#include <cmath>

#include "edgegrasp/edge_fw/offload/eligibility.hpp"

namespace edgegrasp::edge_fw::offload {
namespace {

bool fail(std::string* error, std::string message) {
  if (error) *error = std::move(message);
  return false;
}

bool valid_fraction(double v) {
  return std::isfinite(v) && v >= 0 && v <= 1;
}

bool validate(std::span<const OptionSpec> options, double original_accuracy, std::string* error) {
  if (options.empty() || options.size() > kMaxOptions) {
    return fail(error, "option count must be 1.." + std::to_string(kMaxOptions));
  }
  if (!valid_fraction(original_accuracy)) return fail(error, "original_accuracy not in [0, 1]");
  for (std::size_t i = 0; i < options.size(); ++i) {
    const OptionSpec& o = options[i];
    const std::string what = "option " + std::to_string(i) + ": ";
    if (o.name.empty() || o.name.size() > kMaxNameBytes) {
      return fail(error, what + "name must be 1.." + std::to_string(kMaxNameBytes) + " bytes");
    }
    for (std::size_t j = 0; j < i; ++j) {
      if (options[j].name == o.name) return fail(error, what + "duplicate name " + o.name);
    }
    if (o.scheme != Scheme::kLatent && o.scheme != Scheme::kJpeg && o.scheme != Scheme::kRaw &&
        o.scheme != Scheme::kLocal) {
      return fail(error, what + "unknown scheme");
    }
    if (!valid_fraction(o.accuracy)) return fail(error, what + "accuracy not in [0, 1]");
    if (!std::isfinite(o.nominal_bytes) || o.nominal_bytes < 0 || o.nominal_bytes > 1e12) {
      return fail(error, what + "nominal_bytes must be in [0, 1e12]");
    }
    if (!uses_network(o.scheme) && o.nominal_bytes != 0) {
      return fail(error, what + "LOCAL sends no bytes");
    }
    if (o.nominal_edge_compute < Duration::zero() || o.nominal_server_compute < Duration::zero()) {
      return fail(error, what + "nominal compute times must be >= 0");
    }
  }
  return true;
}

}  // namespace

Selector::Selector(const SelectorConfig& config, double original_accuracy)
    : config_(config),
      original_accuracy_(original_accuracy),
      throughput_(config.throughput),
      rtt_(config.rtt, seconds(config.rtt_prior)),
      model_(config.model),
      switch_(config.switching),
      probes_(config.probes) {}

std::optional<Selector> Selector::create(const SelectorConfig& config,
                                         std::span<const OptionSpec> options,
                                         double original_accuracy, std::string* error) {
  if (!validate(options, original_accuracy, error)) return std::nullopt;
  Selector s(config, original_accuracy);
  s.options_.reserve(options.size());
  for (const OptionSpec& o : options) {
    const bool network = uses_network(o.scheme);
    s.options_.push_back(
        OptionState{o, Ewma(config.per_option, o.nominal_bytes),
                    Ewma(config.per_option, seconds(o.nominal_edge_compute)),
                    Ewma(config.per_option, network ? seconds(o.nominal_server_compute) : 0.0),
                    Ewma(config.per_option, 0.0), true});
  }
  return s;
}

std::optional<std::size_t> Selector::current() const {
  if (!switch_.has_current()) return std::nullopt;
  return switch_.current();
}

void Selector::set_available(std::size_t option, bool available) {
  if (option < options_.size()) options_[option].available = available;
}

bool Selector::dominated(const Decision& d, std::size_t i, std::span<const bool> eligible) {
  const OptionEstimate& a = d.options[i];
  if (!uses_network(a.scheme)) return false;
  for (std::size_t j = 0; j < eligible.size(); ++j) {
    const OptionEstimate& b = d.options[j];
    if (j == i || !eligible[j] || !uses_network(b.scheme)) continue;
    const bool no_worse = b.bytes <= a.bytes && b.edge_compute_s <= a.edge_compute_s &&
                          b.server_compute_s <= a.server_compute_s;
    const bool better = b.bytes < a.bytes || b.edge_compute_s < a.edge_compute_s ||
                        b.server_compute_s < a.server_compute_s;
    if (no_worse && (better || j < i)) return true;
  }
  return false;
}

Decision Selector::decide(TimePoint now) {
  const std::size_t n = options_.size();
  const ThroughputEstimate throughput = throughput_.estimate(now);
  const double rtt = rtt_.value();

  Decision d;
  d.seq = ++seq_;
  d.link_up = link_up_;
  d.throughput_bytes_per_s = throughput.bytes_per_s;
  d.throughput_source = throughput.source;
  d.rtt_s = rtt;
  d.theta = model_.coefficients();
  d.model_fitted = model_.fitted();
  d.link_epoch = link_epoch();
  d.option_count = n;

  std::array<double, kMaxOptions> accuracy{};
  std::array<double, kMaxOptions> predicted{};
  std::array<bool, kMaxOptions> available{};
  std::array<bool, kMaxOptions> eligible{};
  for (std::size_t i = 0; i < n; ++i) {
    const OptionState& o = options_[i];
    const bool network = uses_network(o.spec.scheme);
    OptionEstimate& e = d.options[i];
    e.name = o.spec.name;
    e.scheme = o.spec.scheme;
    e.accuracy = o.spec.accuracy;
    e.bytes = network ? o.bytes.value() : 0.0;
    e.edge_compute_s = o.edge_s.value();
    e.server_compute_s = network ? o.server_s.value() : 0.0;
    const double shared = throughput.bytes_per_s > 0 ? e.bytes / throughput.bytes_per_s : HUGE_VAL;
    e.transfer_s = network ? shared : 0.0;
    if (network && o.transfer_s.fresh(now, config_.own_transfer_fresh_for)) {
      e.transfer_s = std::max(shared, o.transfer_s.value());
    }
    accuracy[i] = e.accuracy;
    available[i] = o.available && (link_up_ || !network);
  }
  // More bytes never cross faster: an option's transfer time is at least the own (fresh) transfer
  // time of every option with no more bytes. Without it, an option used less often (or never
  // probed, being dominated) looks faster than the one whose slow frames were just measured.
  for (std::size_t i = 0; i < n; ++i) {
    if (!uses_network(options_[i].spec.scheme)) continue;
    for (std::size_t j = 0; j < n; ++j) {
      const OptionState& other = options_[j];
      if (j == i || !uses_network(other.spec.scheme) || d.options[j].bytes > d.options[i].bytes ||
          !other.transfer_s.fresh(now, config_.own_transfer_fresh_for)) {
        continue;
      }
      d.options[i].transfer_s = std::max(d.options[i].transfer_s, other.transfer_s.value());
    }
  }
  for (std::size_t i = 0; i < n; ++i) {
    OptionEstimate& e = d.options[i];
    e.predicted_s = model_.predict(
        transfer_features(e.scheme, e.transfer_s, rtt, e.edge_compute_s, e.server_compute_s));
    predicted[i] = e.predicted_s;
  }
  const std::span<const double> predicted_view(predicted.data(), n);
  const std::span<const bool> eligible_view(eligible.data(), n);
  const Eligibility eligibility =
      evaluate_eligibility(original_accuracy_, config_.accuracy_margin, {accuracy.data(), n},
                           {available.data(), n}, predicted_view, {eligible.data(), n});
  for (std::size_t i = 0; i < n; ++i) d.options[i].eligible = eligible[i];

  const SwitchResult step = switch_.step(now, predicted_view, eligible_view, eligibility.fallback);
  d.current = step.option;
  d.option = step.option;
  d.reason = step.reason;
  if (step.reason == Reason::kHold) {
    // A network option with at least the bytes, edge and server compute of another eligible one
    // can never be predicted better (θ > 0): probing it would only cost latency.
    std::array<bool, kMaxOptions> worth_probing{};
    for (std::size_t i = 0; i < n; ++i) {
      worth_probing[i] = eligible[i] && !dominated(d, i, {eligible.data(), n});
    }
    const std::span<const bool> probe_view(worth_probing.data(), n);
    const bool link_quiet = !throughput_.holding(now) && !rtt_.holding(now);
    if (const auto probe = probes_.pick(now, step.option, predicted_view, probe_view, link_quiet)) {
      d.option = *probe;
      d.reason = Reason::kProbe;
      d.probe = true;
    }
  }
  probes_.record(now, d.option, d.probe);
  return d;
}

void Selector::on_write_complete(TimePoint now, std::size_t option, const WriteSample& sample) {
  const SampleFate fate = throughput_.on_write(now, sample);
  // A held outlier on a probed option: probe it once more so a real change is confirmed now.
  if (fate == SampleFate::kHeld && option < options_.size() &&
      (!switch_.has_current() || option != switch_.current())) {
    probes_.request_confirm(option);
  }
}

void Selector::on_write_pending(TimePoint now, std::size_t option, std::size_t bytes,
                                Duration elapsed) {
  if (option >= options_.size()) return;
  throughput_.on_write_pending(now, bytes, elapsed);
}

void Selector::on_tcp_info(TimePoint now, const TcpInfoSample& info) {
  if (info.delivery_rate_bytes_per_s > 0) {
    throughput_.on_delivery_rate(now, info.delivery_rate_bytes_per_s, info.app_limited);
  }
  if (info.rtt > Duration::zero()) rtt_.add(now, seconds(info.rtt));
}

void Selector::on_rtt(TimePoint now, Duration rtt) {
  if (rtt > Duration::zero()) rtt_.add(now, seconds(rtt));
}

bool Selector::features_still_valid(TimePoint now, const Decision& decision) const {
  if (decision.link_epoch != link_epoch()) return false;
  const double ratio = config_.stale_ratio;
  auto near = [ratio](double a, double b) { return a <= b * ratio && b <= a * ratio; };
  return near(throughput_.estimate(now).bytes_per_s, decision.throughput_bytes_per_s) &&
         near(rtt_.value(), decision.rtt_s);
}

void Selector::on_frame_result(TimePoint now, const Decision& decision, const FrameResult& result) {
  if (decision.option >= options_.size() || decision.option_count != options_.size()) return;
  OptionState& o = options_[decision.option];
  const OptionEstimate& e = decision.options[decision.option];
  const bool network = uses_network(o.spec.scheme);
  if (network && result.bytes_sent > 0) o.bytes.add(now, static_cast<double>(result.bytes_sent));
  if (result.edge_compute >= Duration::zero()) o.edge_s.add(now, seconds(result.edge_compute));
  if (network && result.server_compute >= Duration::zero()) {
    o.server_s.add(now, seconds(result.server_compute));
  }
  const bool measured = result.latency >= Duration::zero() &&
                        result.edge_compute >= Duration::zero() &&
                        result.server_compute >= Duration::zero();
  if (network && measured) {
    // The bytes crossed the link before the answer could leave: a lower bound on the rate.
    const auto rtt_half =
        std::chrono::duration_cast<Duration>(std::chrono::duration<double>(0.5 * decision.rtt_s));
    const Duration transfer =
        result.latency - result.edge_compute - result.server_compute - rtt_half;
    throughput_.on_transfer_bound(now, result.bytes_sent, transfer);
    // The option's own transfer time, in the model's terms (latency = transfer + rtt + edge +
    // server): the whole RTT comes off, not half as for the rate's lower bound above.
    o.transfer_s.add(now, std::max(0.0, seconds(transfer) - 0.5 * decision.rtt_s));
  }
  // Fit only frames whose features were still right when they finished: if the link estimates
  // were surprised or moved by more than stale_ratio meanwhile, the frame's error was theirs,
  // and fitting it would bend θ to explain a stale input (seen: after a 1000 → 1 Mbit/s drop, a
  // probe's 40 ms of unexplained transfer pushed the transfer term to its bound).
  if (network && !features_still_valid(now, decision)) return;
  // The compute terms use this frame's measured times: they are the inputs an ideal estimator
  // would have given, so the fit learns how inputs map to latency, not the estimators' lag.
  const double bytes = network ? static_cast<double>(result.bytes_sent) : 0.0;
  // The transfer time the decision used for this option, scaled to the bytes actually sent.
  const double transfer = e.bytes > 0 ? e.transfer_s * bytes / e.bytes : e.transfer_s;
  const double edge =
      result.edge_compute >= Duration::zero() ? seconds(result.edge_compute) : e.edge_compute_s;
  const double server = result.server_compute >= Duration::zero() ? seconds(result.server_compute)
                                                                  : e.server_compute_s;
  model_.observe(now, transfer_features(o.spec.scheme, transfer, decision.rtt_s, edge, server),
                 seconds(result.latency));
}

}  // namespace edgegrasp::edge_fw::offload
