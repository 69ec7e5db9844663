#pragma once
// Heartbeat consumer (CiA 301 §7.2.8.3.2.2): the node must be heard within `consumer_time`.
#include <cstdint>
#include <optional>

#include "edgegrasp/hal/can_frame.hpp"
#include "edgegrasp/hal/canopen/protocol.hpp"
#include "edgegrasp/hal/clock.hpp"

namespace edgegrasp::hal::canopen {

class HeartbeatConsumer {
 public:
  HeartbeatConsumer(uint8_t node, Duration consumer_time)
      : node_(node), consumer_time_(consumer_time) {}

  /// Starts supervision: the first heartbeat is due within consumer_time from `now`.
  void arm(TimePoint now) {
    armed_ = true;
    lost_ = false;
    last_ = now;
  }
  void disarm() { armed_ = false; }
  /// Returns the node state if `frame` is this node's heartbeat.
  std::optional<NmtState> on_frame(const CanFrame& frame, TimePoint now);
  /// True once (the poll that detects it) when the consumer time has passed without a heartbeat.
  bool poll_lost(TimePoint now);

  bool armed() const { return armed_; }
  std::optional<NmtState> last_state() const { return state_; }

 private:
  uint8_t node_;
  Duration consumer_time_;
  bool armed_ = false;
  bool lost_ = false;
  TimePoint last_{};
  std::optional<NmtState> state_;
};

}  // namespace edgegrasp::hal::canopen
