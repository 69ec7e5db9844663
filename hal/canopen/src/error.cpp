#include "edgegrasp/hal/canopen/error.hpp"

namespace edgegrasp::hal::canopen {

std::string_view to_string(Error error) {
  switch (error) {
    case Error::kNone:
      return "none";
    case Error::kSdoTimeout:
      return "sdo-timeout";
    case Error::kSdoAbort:
      return "sdo-abort";
    case Error::kSdoProtocol:
      return "sdo-protocol";
    case Error::kWrongDeviceType:
      return "wrong-device-type";
    case Error::kModeNotAccepted:
      return "mode-not-accepted";
    case Error::kStateTimeout:
      return "state-timeout";
    case Error::kSetpointTimeout:
      return "setpoint-timeout";
    case Error::kMotionTimeout:
      return "motion-timeout";
    case Error::kHeartbeatLost:
      return "heartbeat-lost";
    case Error::kNodeStateChanged:
      return "node-state-changed";
    case Error::kEmergency:
      return "emergency";
    case Error::kDriveFault:
      return "drive-fault";
    case Error::kDriveDisabled:
      return "drive-disabled";
    case Error::kBusError:
      return "bus-error";
    case Error::kStaleCommand:
      return "stale-command";
    case Error::kNotReady:
      return "not-ready";
    case Error::kBusy:
      return "busy";
    case Error::kInvalidArgument:
      return "invalid-argument";
    case Error::kInvalidConfig:
      return "invalid-config";
  }
  return "unknown";
}

}  // namespace edgegrasp::hal::canopen
