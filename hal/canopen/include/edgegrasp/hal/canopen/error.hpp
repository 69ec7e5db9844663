#pragma once
// The one error enum of the CANopen master and the gripper driver. Every value says what failed
// and what the driver did about it.
#include <cstdint>
#include <string_view>

namespace edgegrasp::hal::canopen {

enum class Error : uint8_t {
  kNone = 0,
  kSdoTimeout,        ///< no SDO response within the SDO timeout; the client sent abort 0x05040000
  kSdoAbort,          ///< the node aborted the transfer (any index it named); last_abort_code()
  kSdoProtocol,       ///< unexpected SDO response (wrong index, segmented transfer); aborted
  kWrongDeviceType,   ///< 0x1000 does not name the CiA 402 drive profile; bring-up stopped
  kModeNotAccepted,   ///< 0x6061 did not report profile position (1) after writing 0x6060
  kStateTimeout,      ///< a CiA 402 state transition did not happen within the state timeout
  kSetpointTimeout,   ///< the drive did not acknowledge a set-point (statusword bit 12)
  kMotionTimeout,     ///< command watchdog: a motion did not finish in time; quick stop sent
  kHeartbeatLost,     ///< no heartbeat within the consumer time; quick stop sent
  kNodeStateChanged,  ///< the node left OPERATIONAL (reset, stopped, pre-operational)
  kEmergency,         ///< an EMCY with a non-zero error code arrived; quick stop sent
  kDriveFault,        ///< the statusword reports Fault; quick stop sent, 0x603F read as the code
  kDriveDisabled,     ///< the drive left Operation enabled without a fault (e.g. another master)
  kBusError,          ///< the CAN interface is down, a TX queue overflowed or bus-off was seen
  kStaleCommand,      ///< refused: the command's observation is older than max_command_age
  kNotReady,          ///< refused: the gripper is not enabled (bring-up running or faulted)
  kBusy,              ///< refused: an SDO-based step of the previous command is still running
  kInvalidArgument,   ///< refused: NaN/inf width or force, negative force
  kInvalidConfig,     ///< the configuration is inconsistent (see validate())
};

/// Short stable name ("sdo-timeout"), for logs and the ctl tool.
std::string_view to_string(Error error);

}  // namespace edgegrasp::hal::canopen
