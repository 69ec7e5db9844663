#pragma once
// A fault one part of the gripper driver found. The parts only report it; GripperDriver::raise
// applies it (the driver's one fault path): quick stop, fault state, error, heartbeat supervision.
#include <cstdint>

#include "edgegrasp/hal/canopen/error.hpp"
#include "edgegrasp/hal/gripper.hpp"

namespace edgegrasp::hal::canopen {

struct Fault {
  Error error = Error::kNone;  ///< kNone: nothing is wrong
  GripperFault kind = GripperFault::kNone;
  uint16_t code = 0;           ///< the device's error code when known (EMCY)
  bool quick_stop = false;     ///< send a quick stop on RPDO1 at once (when it is configured)
  bool needs_bringup = false;  ///< the node lost (or never got) its configuration: reset_fault()
                               ///< runs the whole bring-up again
  explicit operator bool() const { return error != Error::kNone; }
};

/// A failed SDO transfer: kTimeout when the node did not answer, kConfiguration otherwise (abort,
/// protocol error).
constexpr Fault sdo_fault(Error error, bool needs_bringup) {
  return {
      .error = error,
      .kind = error == Error::kSdoTimeout ? GripperFault::kTimeout : GripperFault::kConfiguration,
      .needs_bringup = needs_bringup};
}

}  // namespace edgegrasp::hal::canopen
