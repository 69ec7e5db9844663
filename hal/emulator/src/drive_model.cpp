#include "edgegrasp/hal/emulator/drive_model.hpp"

#include <algorithm>
#include <cmath>

namespace edgegrasp::hal::emulator {

namespace cia402 = canopen::cia402;
using cia402::State;

void DriveModel::write_controlword(uint16_t cw, int32_t target_position) {
  const uint16_t prev = last_cw_;
  last_cw_ = cw;
  // Fault reset acts on the rising edge of bit 7 (transition 15).
  if (state_ == State::kFault) {
    if ((cw & 0x80) != 0 && (prev & 0x80) == 0) {
      state_ = State::kSwitchOnDisabled;
      error_code_ = 0;
      fault_cleared_ = true;
    }
    return;
  }
  if ((cw & 0x80) != 0) return;  // fault reset outside Fault: no transition
  const bool shutdown = (cw & 0x87) == 0x06;
  const bool switch_on = (cw & 0x8F) == 0x07;
  const bool enable = (cw & 0x8F) == 0x0F;
  const bool disable_voltage = (cw & 0x82) == 0x00;
  const bool quick = (cw & 0x86) == 0x02;
  switch (state_) {
    case State::kSwitchOnDisabled:
      if (shutdown) state_ = State::kReadyToSwitchOn;  // 2
      break;
    case State::kReadyToSwitchOn:
      if (switch_on)
        state_ = State::kSwitchedOn;  // 3
      else if (disable_voltage || quick)
        state_ = State::kSwitchOnDisabled;  // 7
      break;
    case State::kSwitchedOn:
      if (enable)
        state_ = State::kOperationEnabled;  // 4
      else if (shutdown)
        state_ = State::kReadyToSwitchOn;  // 6
      else if (disable_voltage || quick)
        state_ = State::kSwitchOnDisabled;  // 10
      break;
    case State::kOperationEnabled:
      if (quick) {
        quick_stop();  // 11
      } else if (disable_voltage) {
        state_ = State::kSwitchOnDisabled;  // 9
        moving_ = false;
      } else if (shutdown) {
        state_ = State::kReadyToSwitchOn;  // 8
        moving_ = false;
      } else if (switch_on) {
        state_ = State::kSwitchedOn;  // 5
        moving_ = false;
      }
      break;
    case State::kQuickStopActive:
      if (disable_voltage) state_ = State::kSwitchOnDisabled;  // 12
      break;
    default:
      break;
  }
  if (state_ != State::kOperationEnabled) {
    setpoint_ack_ = false;
    return;
  }
  // Profile position: a rising edge of bit 4 takes the target (absolute, bit 6 = 0).
  halted_ = (cw & cia402::kCwHalt) != 0;
  if ((cw & cia402::kCwNewSetpoint) != 0 && (prev & cia402::kCwNewSetpoint) == 0) {
    const bool immediately = (cw & cia402::kCwChangeImmediately) != 0;
    if (immediately || !moving_) {
      const int32_t clamped =
          std::clamp(target_position, limits_.min_position, limits_.max_position);
      internal_limit_ = clamped != target_position;
      target_ = clamped;
      moving_ = true;
      target_reached_ = false;
      if (target_ > position_) held_ = false;  // opening releases the object
      setpoint_ack_ = true;
    }
  } else if ((cw & cia402::kCwNewSetpoint) == 0) {
    setpoint_ack_ = false;
  }
}

void DriveModel::tick(TimePoint now, uint32_t velocity) {
  const double dt = ticked_ ? std::chrono::duration<double>(now - last_tick_).count() : 0.0;
  last_tick_ = now;
  ticked_ = true;
  if (state_ == State::kQuickStopActive) {
    // Quick stop option code 2: stop on the ramp, then Switch on disabled. The ramp is instant.
    moving_ = false;
    state_ = State::kSwitchOnDisabled;
    return;
  }
  if (state_ != State::kOperationEnabled || !moving_ || halted_ || dt <= 0.0) return;
  const double step = static_cast<double>(velocity) * dt;
  const double remaining = static_cast<double>(target_) - exact_position_;
  if (std::abs(remaining) <= step) {
    exact_position_ = target_;
  } else {
    exact_position_ += remaining > 0 ? step : -step;
  }
  // Closing onto an object: the jaws stop at the object's width and hold it.
  if (remaining < 0 && object_position_ > limits_.min_position &&
      exact_position_ <= object_position_ && position_ >= object_position_) {
    exact_position_ = object_position_;
    position_ = object_position_;
    moving_ = false;
    held_ = true;
    target_reached_ = true;
    return;
  }
  position_ = static_cast<int32_t>(std::lround(exact_position_));
  if (position_ == target_) {
    moving_ = false;
    target_reached_ = true;
  }
}

void DriveModel::inject_fault(uint16_t error_code) {
  state_ = State::kFault;
  error_code_ = error_code;
  moving_ = false;
  setpoint_ack_ = false;
}

void DriveModel::quick_stop() {
  if (state_ == State::kOperationEnabled) {
    state_ = State::kQuickStopActive;
    moving_ = false;
    target_reached_ = true;
  }
}

void DriveModel::reset(int32_t position) {
  *this = DriveModel(limits_, position);
}

uint16_t DriveModel::statusword() const {
  uint16_t sw = cia402::state_bits(state_) | cia402::kSwRemote;
  if (state_ == State::kOperationEnabled || state_ == State::kSwitchedOn ||
      state_ == State::kReadyToSwitchOn) {
    sw |= cia402::kSwVoltageEnabled;
  }
  if (state_ == State::kOperationEnabled) {
    if (target_reached_ || halted_) sw |= cia402::kSwTargetReached;
    if (setpoint_ack_) sw |= cia402::kSwSetpointAck;
    if (internal_limit_) sw |= cia402::kSwInternalLimit;
    if (held_) sw |= cia402::kSwObjectHeld;
  }
  return sw;
}

}  // namespace edgegrasp::hal::emulator
