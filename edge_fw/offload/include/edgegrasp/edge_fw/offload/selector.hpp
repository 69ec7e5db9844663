#pragma once
// AUTO: picks, per frame, the configured option with the lowest predicted end-to-end latency among
// those accurate enough, from online estimates the app feeds in. Pure logic: the caller owns the
// clock (every call takes `now`) and the I/O. Nothing allocates after create().
//
// Per frame, the app calls:
//   decide(now)                              at capture, before encoding: where this frame goes
//   on_write_complete(now, option, sample)   when the FRAME's write completed
//   on_write_pending(now, option, bytes, t)  while a write is still pending (optional, periodic)
//   on_tcp_info(now, info)                   after a write, if it read TCP_INFO (optional)
//   on_frame_result(now, decision, result)   on GRASPS (or when a LOCAL detection finished)
// and, as they happen: on_rtt(now, rtt) on PONG, set_link_up(up) on disconnect/reconnect,
// set_available(option, ok) when an option stops working or recovers.
#include <cstddef>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "edgegrasp/edge_fw/offload/decision.hpp"
#include "edgegrasp/edge_fw/offload/ewma.hpp"
#include "edgegrasp/edge_fw/offload/latency_model.hpp"
#include "edgegrasp/edge_fw/offload/option.hpp"
#include "edgegrasp/edge_fw/offload/probe_scheduler.hpp"
#include "edgegrasp/edge_fw/offload/switch_rule.hpp"
#include "edgegrasp/edge_fw/offload/throughput_estimator.hpp"

namespace edgegrasp::edge_fw::offload {

/// Defaults are tuned so AUTO follows an uplink change within 2 s at 10–30 frames/s (README).
struct SelectorConfig {
  double accuracy_margin = 0.02;  ///< eligible: accuracy ≥ original − this
  SwitchConfig switching{};
  ProbeConfig probes{};
  ThroughputConfig throughput{};
  EwmaConfig rtt{.half_life = std::chrono::seconds(1)};
  Duration rtt_prior = std::chrono::milliseconds(20);
  /// Per-option edge compute, server compute and payload size.
  EwmaConfig per_option{.half_life = std::chrono::seconds(1)};
  /// An option's own observed transfer time counts (when longer than bytes / throughput) while
  /// its last sample is this recent; older, the shared throughput estimate alone decides, so an
  /// option that stopped being used is tried again when the link may have changed.
  Duration own_transfer_fresh_for = std::chrono::seconds(2);
  LatencyModelConfig model{};
  /// A network frame trains the model only if throughput and RTT estimates at its completion are
  /// within this factor of those it was sent with (and no estimator was surprised meanwhile).
  double stale_ratio = 1.5;
};

/// One finished frame, as measured. A negative duration means "not measured": that estimate is
/// left alone (and a frame without a latency does not train the model).
struct FrameResult {
  std::size_t bytes_sent = 0;   ///< the FRAME message's bytes (0 for LOCAL)
  Duration edge_compute{-1};    ///< this frame's encode / JPEG / local detect
  Duration server_compute{-1};  ///< GRASPS queue_us + decode_us + detect_us
  Duration latency{-1};         ///< capture → grasps available on the edge
};

class Selector {
 public:
  /// Nullopt (and *error says why) unless 1..kMaxOptions options with unique, non-empty names of
  /// at most kMaxNameBytes, accuracies in [0, 1], finite non-negative priors and no bytes for
  /// LOCAL; original_accuracy in [0, 1].
  static std::optional<Selector> create(const SelectorConfig& config,
                                        std::span<const OptionSpec> options,
                                        double original_accuracy, std::string* error = nullptr);

  /// Where the frame captured at `now` goes, and why.
  Decision decide(TimePoint now);

  /// A completed write of a frame sent on `option` (throughput sample).
  void on_write_complete(TimePoint now, std::size_t option, const WriteSample& sample);
  /// A write on `option` still incomplete after `elapsed` (call it now and then while one is
  /// pending, e.g. every 100 ms): lowers the throughput estimate when the link stalls.
  void on_write_pending(TimePoint now, std::size_t option, std::size_t bytes, Duration elapsed);
  /// TCP_INFO read after a write: delivery rate (throughput) and tcpi_rtt (RTT).
  void on_tcp_info(TimePoint now, const TcpInfoSample& info);
  /// A PING/PONG round trip.
  void on_rtt(TimePoint now, Duration rtt);
  /// The frame decided by `decision` finished: updates the option's compute and size estimates and
  /// gives the latency model one observation: the bytes sent, the frame's measured compute times,
  /// and the throughput and RTT estimates it was sent with (skipped if those went stale).
  void on_frame_result(TimePoint now, const Decision& decision, const FrameResult& result);

  /// Link down: every network option is ineligible until it is up again.
  void set_link_up(bool up) { link_up_ = up; }
  /// An option that fails at run time (encoder error, server refuses the scheme) can be disabled.
  void set_available(std::size_t option, bool available);

  std::size_t option_count() const { return options_.size(); }
  const OptionSpec& option(std::size_t i) const { return options_[i].spec; }
  /// The current option (not a probe's); nullopt before the first decision.
  std::optional<std::size_t> current() const;
  const LatencyModel& model() const { return model_; }
  ThroughputEstimate throughput(TimePoint now) const { return throughput_.estimate(now); }
  double rtt_s() const { return rtt_.value(); }

 private:
  struct OptionState {
    OptionSpec spec;
    Ewma bytes;
    Ewma edge_s;
    Ewma server_s;
    Ewma transfer_s;  ///< its own frames' transfer time: latency - edge - server - rtt
    bool available = true;
  };
  Selector(const SelectorConfig& config, double original_accuracy);
  bool features_still_valid(TimePoint now, const Decision& decision) const;
  static bool dominated(const Decision& d, std::size_t i, std::span<const bool> eligible);
  std::uint32_t link_epoch() const { return throughput_.surprises() + rtt_.surprises(); }

  SelectorConfig config_;
  double original_accuracy_;
  std::vector<OptionState> options_;
  ThroughputEstimator throughput_;
  Ewma rtt_;
  LatencyModel model_;
  SwitchRule switch_;
  ProbeScheduler probes_;
  bool link_up_ = true;
  std::uint64_t seq_ = 0;
};

}  // namespace edgegrasp::edge_fw::offload
