#pragma once
// A parallel-jaw gripper: open to a width, close with a force limit, report state and faults.
// Commands carry the time of the observation they were built from, so a stale grasp is refused.
#include <cstdint>

#include "edgegrasp/hal/clock.hpp"

namespace edgegrasp::hal {

/// Return convention of the command calls. Anything but kAccepted means nothing was sent.
enum class GripperResult : uint8_t {
  kAccepted,         ///< the command went out (possibly clamped to the configured limits)
  kStale,            ///< the observation behind the command is older than the allowed age
  kNotReady,         ///< not enabled yet, or faulted: call reset_fault() / wait for bring-up
  kBusy,             ///< a previous operation is still being configured; retry after poll()
  kInvalidArgument,  ///< not a number, negative force, ...
};

enum class GripperMode : uint8_t {
  kOffline,   ///< not brought up, or communication lost
  kStarting,  ///< bring-up (configuration and enabling) in progress
  kIdle,      ///< enabled, not moving
  kMoving,    ///< a move or close is in progress
  kHolding,   ///< closed on an object: the jaws stalled at the force limit
  kFault,     ///< stopped because of a fault; see fault and fault_code
};

enum class GripperFault : uint8_t {
  kNone,
  kDrive,              ///< the drive reports a fault (CiA 402 Fault state); fault_code = 0x603F
  kEmergency,          ///< an EMCY message arrived; fault_code = its error code
  kCommunicationLost,  ///< heartbeat missed
  kTimeout,            ///< the device did not answer (SDO timeout, set-point not acknowledged)
  kMotionTimeout,      ///< a motion did not finish within the command watchdog
  kConfiguration,      ///< bring-up was refused (SDO abort, wrong device type or mode)
};

struct GripperState {
  GripperMode mode = GripperMode::kOffline;
  double width_m = 0.0;  ///< measured jaw opening
  bool object_held = false;
  GripperFault fault = GripperFault::kNone;
  uint16_t fault_code = 0;  ///< device error code (CiA 301/402 error codes) when known
};

class Gripper {
 public:
  virtual ~Gripper() = default;
  /// Moves the jaws to `width_m` (clamped to the configured range). `observed_at` is the capture
  /// time of the data the command was derived from.
  virtual GripperResult open(double width_m, TimePoint observed_at) = 0;
  /// Closes until the jaws stall on an object or reach the minimum width, with the force limited
  /// to `force_n` (clamped to the configured maximum).
  virtual GripperResult close(double force_n, TimePoint observed_at) = 0;
  /// Stops any motion now (quick stop); always sent, no staleness check.
  virtual GripperResult stop() = 0;
  /// Clears a fault and enables the gripper again.
  virtual GripperResult reset_fault() = 0;
  virtual GripperState state() const = 0;
};

}  // namespace edgegrasp::hal
