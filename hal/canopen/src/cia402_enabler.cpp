#include "edgegrasp/hal/canopen/cia402_enabler.hpp"

#include "edgegrasp/hal/canopen/cia402.hpp"

namespace edgegrasp::hal::canopen {

using cia402::State;

void Cia402Enabler::begin(TimePoint now) {
  fault_reset_pending_ = false;
  begin_after_quick_stop(now);
}

void Cia402Enabler::begin_after_fault_reset(TimePoint now) {
  fault_reset_pending_ = true;
  begin_after_quick_stop(now);
}

void Cia402Enabler::begin_after_quick_stop(TimePoint now) {
  answered_ = kNone;
  deadline_ = now + timeout_;
}

Cia402Enabler::Step Cia402Enabler::on_statusword(uint16_t statusword, TimePoint now) {
  const State state = cia402::decode_state(statusword);
  if (state == State::kFault || state == State::kFaultReactionActive) {
    return fault_reset_pending_ ? Step::kWait : Step::kFault;
  }
  fault_reset_pending_ = false;
  uint16_t command = 0;
  switch (state) {
    case State::kSwitchOnDisabled:
      command = cia402::kCwShutdown;
      break;
    case State::kReadyToSwitchOn:
      command = cia402::kCwSwitchOn;
      break;
    case State::kSwitchedOn:
      command = cia402::kCwEnableOperation;
      break;
    case State::kOperationEnabled:
      return Step::kEnabled;
    default:
      return Step::kWait;  // not ready / quick stop active: the drive moves on by itself
  }
  const uint16_t bits = cia402::state_bits(state);
  if (bits == answered_) return Step::kWait;  // a TPDO refresh of a state already answered
  answered_ = bits;
  command_ = command;
  deadline_ = now + timeout_;
  return Step::kCommand;
}

Fault Cia402Enabler::check_timeout(TimePoint now) const {
  if (now < deadline_) return {};
  return {.error = Error::kStateTimeout, .kind = GripperFault::kTimeout};
}

}  // namespace edgegrasp::hal::canopen
