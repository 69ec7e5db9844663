#pragma once
// CiA 402 drive profile: objects, controlword commands and the statusword state decoding.
#include <cstdint>
#include <string_view>

namespace edgegrasp::hal::canopen::cia402 {

// Objects (all sub-index 0).
inline constexpr uint16_t kDeviceType = 0x1000;  // low 16 bits = 402 (0x0192) for drives
inline constexpr uint16_t kHeartbeatTime = 0x1017;
inline constexpr uint16_t kErrorCode = 0x603F;
inline constexpr uint16_t kControlword = 0x6040;
inline constexpr uint16_t kStatusword = 0x6041;
inline constexpr uint16_t kModesOfOperation = 0x6060;
inline constexpr uint16_t kModesDisplay = 0x6061;
inline constexpr uint16_t kPositionActual = 0x6064;
inline constexpr uint16_t kMaxTorque = 0x6072;  // per mille of rated torque (force, for a gripper)
inline constexpr uint16_t kTargetPosition = 0x607A;
inline constexpr uint16_t kProfileVelocity = 0x6081;
inline constexpr uint16_t kProfile402 = 0x0192;
inline constexpr int8_t kModeProfilePosition = 1;

// Controlword commands (bits 0..3 and 7 select the transition, §6.2).
inline constexpr uint16_t kCwDisableVoltage = 0x0000;
inline constexpr uint16_t kCwQuickStop = 0x0002;
inline constexpr uint16_t kCwShutdown = 0x0006;
inline constexpr uint16_t kCwSwitchOn = 0x0007;
inline constexpr uint16_t kCwEnableOperation = 0x000F;
inline constexpr uint16_t kCwFaultReset = 0x0080;  // acts on the rising edge of bit 7
// Profile position mode bits.
inline constexpr uint16_t kCwNewSetpoint = 0x0010;        // bit 4, rising edge starts a move
inline constexpr uint16_t kCwChangeImmediately = 0x0020;  // bit 5
inline constexpr uint16_t kCwHalt = 0x0100;               // bit 8

// Statusword bits.
inline constexpr uint16_t kSwVoltageEnabled = 0x0010;
inline constexpr uint16_t kSwQuickStopInactive = 0x0020;  // bit 5 is 0 while quick stop is active
inline constexpr uint16_t kSwWarning = 0x0080;
inline constexpr uint16_t kSwRemote = 0x0200;
inline constexpr uint16_t kSwTargetReached = 0x0400;   // bit 10
inline constexpr uint16_t kSwInternalLimit = 0x0800;   // bit 11
inline constexpr uint16_t kSwSetpointAck = 0x1000;     // bit 12 in profile position mode
inline constexpr uint16_t kSwFollowingError = 0x2000;  // bit 13
/// Bit 14 (manufacturer-specific): the jaws stalled on an object at the force limit. This is the
/// convention of our emulator and the Schunk-style modules it models.
inline constexpr uint16_t kSwObjectHeld = 0x4000;

enum class State : uint8_t {
  kNotReadyToSwitchOn,
  kSwitchOnDisabled,
  kReadyToSwitchOn,
  kSwitchedOn,
  kOperationEnabled,
  kQuickStopActive,
  kFaultReactionActive,
  kFault,
};

/// Decodes the state from the statusword with the masks of CiA 402 table 30.
constexpr State decode_state(uint16_t sw) {
  if ((sw & 0x4F) == 0x00) return State::kNotReadyToSwitchOn;
  if ((sw & 0x4F) == 0x40) return State::kSwitchOnDisabled;
  if ((sw & 0x6F) == 0x21) return State::kReadyToSwitchOn;
  if ((sw & 0x6F) == 0x23) return State::kSwitchedOn;
  if ((sw & 0x6F) == 0x27) return State::kOperationEnabled;
  if ((sw & 0x6F) == 0x07) return State::kQuickStopActive;
  if ((sw & 0x4F) == 0x0F) return State::kFaultReactionActive;
  if ((sw & 0x4F) == 0x08) return State::kFault;
  return State::kNotReadyToSwitchOn;  // undefined bit patterns: treat as not ready
}

/// The statusword bits 0..6 a drive reports in `state` (the inverse of decode_state).
constexpr uint16_t state_bits(State state) {
  switch (state) {
    case State::kNotReadyToSwitchOn:
      return 0x0000;
    case State::kSwitchOnDisabled:
      return 0x0040;
    case State::kReadyToSwitchOn:
      return 0x0021;
    case State::kSwitchedOn:
      return 0x0023;
    case State::kOperationEnabled:
      return 0x0027;
    case State::kQuickStopActive:
      return 0x0007;
    case State::kFaultReactionActive:
      return 0x000F;
    case State::kFault:
      return 0x0008;
  }
  return 0;
}

std::string_view to_string(State state);

}  // namespace edgegrasp::hal::canopen::cia402
