#include "edgegrasp/server/metrics/server_metrics.hpp"

namespace edgegrasp::server::metrics {

ServerMetrics::ServerMetrics()
    : queue_seconds(Histogram::latency_buckets()),
      decode_seconds(Histogram::latency_buckets()),
      detect_seconds(Histogram::latency_buckets()),
      total_seconds(Histogram::latency_buckets()),
      batch_size(Histogram::batch_buckets()) {}

void ServerMetrics::frame_in(const std::string& device) {
  const std::lock_guard lock(mutex_);
  ++devices_[device].frames_in;
}
void ServerMetrics::frame_dropped(const std::string& device) {
  const std::lock_guard lock(mutex_);
  ++devices_[device].frames_dropped;
}
void ServerMetrics::frame_expired(const std::string& device) {
  const std::lock_guard lock(mutex_);
  ++devices_[device].frames_expired;
}
void ServerMetrics::frame_failed(const std::string& device) {
  const std::lock_guard lock(mutex_);
  ++devices_[device].frames_failed;
}
void ServerMetrics::frame_done(const std::string& device) {
  const std::lock_guard lock(mutex_);
  ++devices_[device].frames_done;
}
std::map<std::string, DeviceCounters> ServerMetrics::devices() const {
  const std::lock_guard lock(mutex_);
  return devices_;
}

}  // namespace edgegrasp::server::metrics
