#include "edgegrasp/hal/canopen/motion_command.hpp"

namespace edgegrasp::hal::canopen {

void MotionCommand::reset(int32_t position) {
  stage_ = Stage::kIdle;
  target_ = position;
}

Error MotionCommand::request(int32_t target, std::optional<uint16_t> force, TimePoint now) {
  target_ = target;
  if (!force) return Error::kNone;
  if (sdo_.download(cia402::kMaxTorque, 0, *force, 2, now) != Error::kNone) return Error::kBusy;
  stage_ = Stage::kSettingForce;
  return Error::kNone;
}

void MotionCommand::setpoint_sent(TimePoint now) {
  stage_ = Stage::kAwaitAck;
  ack_deadline_ = now + ack_timeout_;
}

MotionCommand::Force MotionCommand::poll_force() {
  if (stage_ != Stage::kSettingForce) return Force::kBusy;
  switch (sdo_.status()) {
    case SdoClient::Status::kDone:
      sdo_.clear();
      return Force::kSet;
    case SdoClient::Status::kFailed:
      sdo_.clear();
      failure_ = sdo_fault(sdo_.error(), false);
      stage_ = Stage::kIdle;
      return Force::kFailed;
    default:
      return Force::kBusy;
  }
}

std::optional<uint16_t> MotionCommand::on_statusword(uint16_t statusword) {
  const bool acked = (statusword & cia402::kSwSetpointAck) != 0;
  if (stage_ == Stage::kAwaitAck && acked) {
    stage_ = Stage::kAwaitReached;
    return kCwMoveAcked;
  }
  if (stage_ == Stage::kAwaitReached && !acked && (statusword & cia402::kSwTargetReached) != 0) {
    stage_ = (statusword & cia402::kSwObjectHeld) != 0 ? Stage::kHolding : Stage::kIdle;
  }
  return std::nullopt;
}

Fault MotionCommand::check_timeout(TimePoint now) const {
  if (stage_ != Stage::kAwaitAck || now < ack_deadline_) return {};
  return {.error = Error::kSetpointTimeout, .kind = GripperFault::kTimeout, .quick_stop = true};
}

}  // namespace edgegrasp::hal::canopen
