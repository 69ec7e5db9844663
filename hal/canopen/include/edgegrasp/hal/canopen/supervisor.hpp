#pragma once
// Supervision of the gripper node while the driver runs it: the heartbeat consumer (CiA 301
// §7.2.8.3.2.2; boot-up, leaving OPERATIONAL, silence), emergency messages (§7.2.7) and the command
// watchdog of a move (1.5 x the nominal travel time + a margin).
//
// It reports what it found as a Fault; the driver raises it. What counts as a fault depends on
// what the driver is doing, which it says with a Watch for every frame.
#include <cstdint>

#include "edgegrasp/hal/can_frame.hpp"
#include "edgegrasp/hal/canopen/fault.hpp"
#include "edgegrasp/hal/canopen/gripper_config.hpp"
#include "edgegrasp/hal/canopen/heartbeat_consumer.hpp"
#include "edgegrasp/hal/clock.hpp"

namespace edgegrasp::hal::canopen {

class Supervisor {
 public:
  /// What the driver's phase makes a fault.
  struct Watch {
    bool emergencies = false;  ///< an EMCY with an error code is a fault (quick stop)
    bool configured = false;   ///< the node was configured: a boot-up means it lost that
    bool operational = false;  ///< RPDO1 is live: the node must stay OPERATIONAL (quick stop)
  };
  /// What a frame was.
  struct Verdict {
    bool consumed = false;  ///< the node's heartbeat or EMCY
    Fault fault;            ///< set when it is a fault under the Watch given
  };

  /// Node, heartbeat consumer time, and the watchdog's speed and margin from `config`.
  explicit Supervisor(const GripperConfig& config);

  /// Starts heartbeat supervision: the first heartbeat is due within the consumer time from `now`.
  void arm(TimePoint now) { heartbeat_.arm(now); }
  /// Stops it (a lost or rebooted node, until bring-up arms it again).
  void disarm() { heartbeat_.disarm(); }
  bool armed() const { return heartbeat_.armed(); }

  /// Offers a received frame.
  Verdict on_frame(const CanFrame& frame, TimePoint now, const Watch& watch);
  /// kHeartbeatLost (quick stop, bring-up again) once, at the poll that finds the consumer time
  /// passed without a heartbeat; disarms.
  Fault poll_heartbeat(TimePoint now);

  /// A move from `from` to `to` (counts) started at `now`.
  void arm_watchdog(TimePoint now, int32_t from, int32_t to);
  /// kMotionTimeout (quick stop) once the watchdog's deadline has passed; the driver asks while a
  /// move is under way.
  Fault check_watchdog(TimePoint now) const;
  TimePoint watchdog_deadline() const { return watchdog_deadline_; }

 private:
  uint8_t node_;
  HeartbeatConsumer heartbeat_;
  double counts_per_s_;
  Duration margin_;
  TimePoint watchdog_deadline_{};
};

}  // namespace edgegrasp::hal::canopen
