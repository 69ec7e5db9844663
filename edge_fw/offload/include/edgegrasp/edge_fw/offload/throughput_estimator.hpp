#pragma once
// The uplink throughput, from three sources the edge has:
//
// 1. Write completions: bytes / (first byte handed to the socket → write complete). Two biases.
//    A write the socket buffer absorbs "completes" before its bytes are on the wire, so a short
//    write says nothing about the link (and bytes/elapsed would be far too high): writes shorter
//    than min_write_duration are dropped unless the caller measured completion as "send queue
//    drained" (SIOCOUTQ reached 0). A write queued behind earlier bytes takes their drain time too
//    (bytes/elapsed too low): the caller passes the bytes queued ahead (SIOCOUTQ at hand-off) and
//    they are counted. What remains is an estimate from the writes that kept the socket busy,
//    which on a small option (a 400-byte latent) is few; probes of bigger options refresh it.
// 2. TCP_INFO's tcpi_delivery_rate: the kernel's delivered-bytes rate over recent round trips,
//    measured at ACK time, so buffering does not bias it. When the flow is application-limited
//    (tcpi_delivery_rate_app_limited: we sent less than the link could carry) it is only a lower
//    bound on the link's rate.
// 3. Completed frames: the answer came back, so the frame's bytes crossed the link within
//    latency − edge compute − server compute − rtt/2 (half the RTT: the propagation the frame and
//    its answer needed at least, counted conservatively since the smoothed RTT includes queueing).
//    A lower bound no buffer can fake; what a fast link gives when every write is too short to
//    measure.
//
// Combination: a fresh (within delivery_fresh_for) non-app-limited delivery rate wins; else the
// more recent of the write estimate and a stale delivery rate; else the prior. Lower bounds then
// raise the result if they are higher: a fresh app-limited delivery rate (the kernel measures it
// per ACK, so it follows a drop), and the latest frame bound, but only while it is fresh and newer
// than every direct (write or delivery) sample, since a bound from before a drop is no bound.
//
// Averages are taken over seconds per byte, not bytes per second: the transfer time a prediction
// needs is bytes × (s/B), and an average of s/B weighs a slow sample as the time it really cost
// (a harmonic mean of rates).
#include <cstddef>
#include <cstdint>

#include "edgegrasp/edge_fw/offload/ewma.hpp"

namespace edgegrasp::edge_fw::offload {

struct ThroughputConfig {
  EwmaConfig ewma{};
  /// Shorter writes (not drained) count as absorbed by the socket buffer.
  Duration min_write_duration = std::chrono::milliseconds(1);
  Duration delivery_fresh_for = std::chrono::seconds(1);
  /// Until measured, assume a slow link (1 Mbit/s): AUTO starts on a small option, and a
  /// probe of RAW is not chosen on a guess.
  double prior_bytes_per_s = 125'000;
  double min_bytes_per_s = 1.0;   ///< estimates are clamped to [min, max]
  double max_bytes_per_s = 1e11;  ///< 800 Gbit/s
};

/// One completed write.
struct WriteSample {
  std::size_t bytes = 0;          ///< bytes of this write (the whole FRAME message as TLS payload)
  Duration elapsed{};             ///< first byte handed to the socket → write complete
  std::size_t queued_before = 0;  ///< bytes already in the send queue at hand-off (SIOCOUTQ)
  bool drained = false;  ///< true: "complete" means the send queue emptied, not write() returned
};

/// What the caller read from getsockopt(TCP_INFO) (zero fields: not available).
struct TcpInfoSample {
  double delivery_rate_bytes_per_s = 0;  ///< tcpi_delivery_rate
  bool app_limited = false;              ///< tcpi_delivery_rate_app_limited
  Duration rtt{};                        ///< tcpi_rtt (the kernel's smoothed RTT)
};

enum class ThroughputSource : std::uint8_t {
  kPrior,
  kWrite,
  kDelivery,
  kDeliveryLowerBound,
  kFrameLowerBound,
};

/// "prior", "write", "delivery", "delivery_lower_bound", "frame_lower_bound".
std::string_view to_string(ThroughputSource source);

struct ThroughputEstimate {
  double bytes_per_s = 0;
  ThroughputSource source = ThroughputSource::kPrior;
};

class ThroughputEstimator {
 public:
  explicit ThroughputEstimator(const ThroughputConfig& config = {});

  /// kRejected when the write is no rate sample (absorbed, zero bytes or time).
  SampleFate on_write(TimePoint now, const WriteSample& sample);
  /// A write of `bytes` still incomplete after `elapsed`: the rate is at most bytes/elapsed. Taken
  /// as a sample when that is below the estimate (a stalled or collapsed link shows before the
  /// write ends); kRejected otherwise.
  SampleFate on_write_pending(TimePoint now, std::size_t bytes, Duration elapsed);
  /// Ignores a zero or non-finite rate.
  SampleFate on_delivery_rate(TimePoint now, double bytes_per_s, bool app_limited);
  /// `bytes` crossed the link within `max_transfer` (a completed frame; see 3. above). Ignored
  /// below min_write_duration, where the subtraction that gave it is mostly noise.
  void on_transfer_bound(TimePoint now, std::size_t bytes, Duration max_transfer);

  ThroughputEstimate estimate(TimePoint now) const;
  /// True while a direct sample is held as a possible change of the link.
  bool holding(TimePoint now) const {
    return write_s_per_byte_.holding(now) || delivery_s_per_byte_.holding(now);
  }
  /// Changes whenever a direct sample surprised an estimator (held outlier or level shift).
  std::uint32_t surprises() const {
    return write_s_per_byte_.surprises() + delivery_s_per_byte_.surprises();
  }

 private:
  void note_direct(TimePoint now, SampleFate fate);

  ThroughputConfig config_;
  Ewma write_s_per_byte_;
  Ewma delivery_s_per_byte_;
  Ewma app_limited_s_per_byte_;
  TimePoint last_direct_{};  ///< the last write or delivery sample not rejected
  bool has_direct_ = false;
  double bound_s_per_byte_ = 0;
  TimePoint bound_at_{};
  bool has_bound_ = false;
};

}  // namespace edgegrasp::edge_fw::offload
