#include "edgegrasp/hal/canopen/heartbeat_consumer.hpp"

#include "edgegrasp/hal/canopen/nmt.hpp"

namespace edgegrasp::hal::canopen {

std::optional<NmtState> HeartbeatConsumer::on_frame(const CanFrame& frame, TimePoint now) {
  const auto state = parse_heartbeat(frame, node_);
  if (!state) return std::nullopt;
  state_ = state;
  last_ = now;
  lost_ = false;
  return state;
}

bool HeartbeatConsumer::poll_lost(TimePoint now) {
  if (!armed_ || lost_) return false;
  if (now - last_ > consumer_time_) {
    lost_ = true;
    return true;
  }
  return false;
}

}  // namespace edgegrasp::hal::canopen
