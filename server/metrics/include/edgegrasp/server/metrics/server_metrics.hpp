#pragma once
// Every figure the server exports, in one place, updated from I/O and worker threads.
#include <atomic>
#include <cstdint>
#include <map>
#include <mutex>
#include <string>

#include "edgegrasp/server/metrics/histogram.hpp"

namespace edgegrasp::server::metrics {

struct DeviceCounters {
  std::uint64_t frames_in = 0;
  std::uint64_t frames_dropped = 0;  // superseded by a newer frame before inference (latest wins)
  std::uint64_t frames_expired = 0;  // waited longer than the staleness deadline (not run)
  std::uint64_t frames_failed = 0;   // decode or detect failed
  std::uint64_t frames_done = 0;     // GRASPS sent
};

class ServerMetrics {
 public:
  ServerMetrics();

  Histogram queue_seconds;   // frame received → inference started
  Histogram decode_seconds;  // entropy decode + decoder (or JPEG/RAW preparation)
  Histogram detect_seconds;  // detector graphs + post-processing
  Histogram total_seconds;   // frame received → GRASPS queued for write
  Histogram batch_size;

  std::atomic<std::int64_t> connections_open{0};
  std::atomic<std::uint64_t> connections_total{0};
  std::atomic<std::uint64_t> connections_refused{0};  // over the limit, TLS or identity failure
  // Pending connections closed to admit newer ones (the pending budget, SPEC.md §8).
  std::atomic<std::uint64_t> connections_evicted{0};
  // Established sessions closed for a newer one of the same device.
  std::atomic<std::uint64_t> connections_replaced{0};
  std::atomic<std::uint64_t> accept_errors{0};  // failed accepts on the robots' port (EMFILE...)
  std::atomic<std::uint64_t> protocol_errors{0};

  void frame_in(const std::string& device);
  void frame_dropped(const std::string& device);
  void frame_expired(const std::string& device);
  void frame_failed(const std::string& device);
  void frame_done(const std::string& device);
  [[nodiscard]] std::map<std::string, DeviceCounters> devices() const;

 private:
  mutable std::mutex mutex_;
  std::map<std::string, DeviceCounters> devices_;
};

}  // namespace edgegrasp::server::metrics
