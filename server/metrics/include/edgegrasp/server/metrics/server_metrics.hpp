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
  std::atomic<std::uint64_t> protocol_errors{0};

  void frame_in(const std::string& device);
  void frame_dropped(const std::string& device);
  void frame_failed(const std::string& device);
  void frame_done(const std::string& device);
  [[nodiscard]] std::map<std::string, DeviceCounters> devices() const;

 private:
  mutable std::mutex mutex_;
  std::map<std::string, DeviceCounters> devices_;
};

}  // namespace edgegrasp::server::metrics
