#include "edgegrasp/hal/canopen/gripper_driver.hpp"

#include <array>
#include <cmath>
#include <cstdio>
#include <optional>

namespace edgegrasp::hal::canopen {
namespace {

using cia402::State;

constexpr uint32_t kCanErrBusOff = 0x40;  // linux/can/error.h CAN_ERR_BUSOFF
// Frames handled per poll: bounds the loop when a babbling node floods the bus.
constexpr int kMaxFramesPerPoll = 256;

constexpr Fault kBusFault{.error = Error::kBusError, .kind = GripperFault::kCommunicationLost};

PdoConfig make_rpdo(uint8_t node) {
  PdoConfig p;
  p.direction = PdoDirection::kReceive;
  p.number = 1;
  p.node = node;
  p.transmission_type = 0xFF;
  p.entries = {{cia402::kControlword, 0, 16}, {cia402::kTargetPosition, 0, 32}};
  return p;
}

PdoConfig make_tpdo(uint8_t node, Duration event_timer) {
  PdoConfig p;
  p.direction = PdoDirection::kTransmit;
  p.number = 1;
  p.node = node;
  p.transmission_type = 0xFF;
  p.event_timer_ms = static_cast<uint16_t>(
      std::chrono::duration_cast<std::chrono::milliseconds>(event_timer).count());
  p.entries = {{cia402::kStatusword, 0, 16}, {cia402::kPositionActual, 0, 32}};
  return p;
}

}  // namespace

GripperDriver::GripperDriver(CanBus& bus, const Clock& clock, GripperConfig config)
    : tx_(bus),
      clock_(clock),
      config_(config),
      sdo_(tx_, config.node_id, config.sdo_timeout),
      rpdo_(make_rpdo(config.node_id)),
      tpdo_(make_tpdo(config.node_id, config.tpdo_event_timer)),
      script_(tx_, sdo_, config, rpdo_, tpdo_),
      enabler_(config.state_timeout),
      motion_(sdo_, config.state_timeout),
      supervisor_(config) {}

Error GripperDriver::start() {
  if (!config_.validate().empty()) {
    last_error_ = Error::kInvalidConfig;
    return last_error_;
  }
  const TimePoint now = clock_.now();
  supervisor_.disarm();
  rpdo_ready_ = false;
  fault_ = GripperFault::kNone;
  fault_code_ = 0;
  last_error_ = Error::kNone;
  // The device type is read before anything is sent that changes the node (SDO works in
  // pre-operational and operational alike): a node that is not ours is left exactly as it was.
  phase_ = Phase::kConfiguring;
  need_full_bringup_ = false;
  script_step(script_.begin(now), now);
  return last_error_ == Error::kBusError ? Error::kBusError : Error::kNone;
}

Error GripperDriver::poll(TimePoint now) {
  error_this_poll_ = Error::kNone;
  if (!tx_.flush() && phase_ != Phase::kOffline) raise(kBusFault);
  CanFrame frame;
  for (int i = 0; i < kMaxFramesPerPoll; ++i) {
    const CanResult r = tx_.bus().receive(frame);
    if (r != CanResult::kOk) {
      if (r == CanResult::kDown && phase_ != Phase::kOffline && phase_ != Phase::kFault) {
        raise(kBusFault);
      }
      break;
    }
    handle_frame(frame, now);
  }
  sdo_.poll(now);
  switch (phase_) {
    case Phase::kConfiguring:
      script_step(script_.step(now), now);
      break;
    case Phase::kOperational:
      switch (motion_.poll_force()) {
        case MotionCommand::Force::kSet:
          begin_move(now);
          break;
        case MotionCommand::Force::kFailed:
          raise(motion_.failure());
          break;
        case MotionCommand::Force::kBusy:
          break;
      }
      break;
    case Phase::kFaultReading:
      if (sdo_.status() == SdoClient::Status::kDone)
        fault_code_ = static_cast<uint16_t>(sdo_.value());
      if (sdo_.status() != SdoClient::Status::kBusy) {
        sdo_.clear();
        phase_ = Phase::kFault;
      }
      break;
    default:
      break;
  }
  check_timers(now);
  return error_this_poll_;
}

void GripperDriver::script_step(BringUpScript::Status status, TimePoint now) {
  if (status == BringUpScript::Status::kRunning) return;
  if (const auto position = script_.position()) actual_position_ = *position;
  if (status == BringUpScript::Status::kFailed) {
    raise(script_.fault());
    return;
  }
  rpdo_ready_ = true;
  supervisor_.arm(now);
  phase_ = Phase::kEnabling;
  enabler_.begin(now);
}

Supervisor::Watch GripperDriver::watch() const {
  const bool faulted = phase_ == Phase::kFault || phase_ == Phase::kFaultReading;
  return {.emergencies = !faulted && phase_ != Phase::kOffline,
          .configured = phase_ != Phase::kOffline && phase_ != Phase::kConfiguring,
          .operational = rpdo_ready_ && !faulted};
}

void GripperDriver::handle_frame(const CanFrame& frame, TimePoint now) {
  if (frame.error()) {
    if ((frame.id & kCanErrBusOff) != 0 && phase_ != Phase::kOffline) {
      Fault bus_off = kBusFault;
      bus_off.needs_bringup = true;
      raise(bus_off);
    }
    return;
  }
  if (sdo_.on_frame(frame)) return;
  if (const Supervisor::Verdict seen = supervisor_.on_frame(frame, now, watch()); seen.consumed) {
    if (seen.fault) raise(seen.fault);
    return;
  }
  if (frame.id == tpdo_.cob_id() && !frame.extended() && !frame.remote()) {
    std::array<uint32_t, 2> v{};
    if (unpack_pdo(frame, tpdo_.entries, v)) {
      handle_tpdo(static_cast<uint16_t>(v[0]), static_cast<int32_t>(v[1]), now);
    }
  }
}

void GripperDriver::handle_tpdo(uint16_t sw, int32_t position, TimePoint now) {
  statusword_ = sw;
  actual_position_ = position;
  if (phase_ == Phase::kEnabling) {
    switch (enabler_.on_statusword(sw, now)) {
      case Cia402Enabler::Step::kCommand:
        send_rpdo(enabler_.command(), actual_position_);
        break;
      case Cia402Enabler::Step::kEnabled:
        phase_ = Phase::kOperational;
        motion_.reset(actual_position_);
        break;
      case Cia402Enabler::Step::kFault:
        drive_fault(now);
        break;
      case Cia402Enabler::Step::kWait:
        break;
    }
    return;
  }
  if (phase_ != Phase::kOperational) return;
  const State state = cia402::decode_state(sw);
  if (state == State::kFault || state == State::kFaultReactionActive) {
    drive_fault(now);
    return;
  }
  if (state != State::kOperationEnabled) {
    raise({.error = Error::kDriveDisabled, .kind = GripperFault::kDrive, .quick_stop = true});
    return;
  }
  // motion_ has taken its next stage before the answer goes out: a refused frame's fault stays.
  if (const auto controlword = motion_.on_statusword(sw)) send_rpdo(*controlword, motion_.target());
}

void GripperDriver::drive_fault(TimePoint now) {
  // The drive has already removed power; the quick stop keeps it from re-enabling on its own.
  raise({.error = Error::kDriveFault, .kind = GripperFault::kDrive, .quick_stop = true});
  if (sdo_.status() != SdoClient::Status::kBusy &&
      sdo_.upload(cia402::kErrorCode, 0, now) == Error::kNone) {
    phase_ = Phase::kFaultReading;
  }
}

void GripperDriver::check_timers(TimePoint now) {
  if (const Fault lost = supervisor_.poll_heartbeat(now)) {
    raise(lost);
    return;
  }
  if (phase_ == Phase::kEnabling) {
    if (const Fault late = enabler_.check_timeout(now)) raise(late);
  } else if (phase_ == Phase::kOperational) {
    if (const Fault late = motion_.check_timeout(now)) {
      raise(late);
    } else if (motion_.moving()) {
      if (const Fault late_move = supervisor_.check_watchdog(now)) raise(late_move);
    }
  }
}

void GripperDriver::raise(const Fault& fault) {
  error_this_poll_ = fault.error;
  last_error_ = fault.error;
  if (fault.quick_stop && rpdo_ready_) send_rpdo(cia402::kCwQuickStop, actual_position_);
  fault_ = fault.kind;
  fault_code_ = fault.code;
  phase_ = Phase::kFault;
  if (fault.needs_bringup) need_full_bringup_ = true;
  // A lost or rebooted node is not supervised further until bring-up re-arms the consumer.
  if (fault.kind == GripperFault::kCommunicationLost) supervisor_.disarm();
}

void GripperDriver::send_rpdo(uint16_t controlword, int32_t target) {
  const std::array<uint32_t, 2> v{controlword, static_cast<uint32_t>(target)};
  last_controlword_ = controlword;
  if (!tx_.send(pack_pdo(rpdo_.cob_id(), rpdo_.entries, v))) {
    // The one fault path: a bus that refuses the frame is lost communication (no quick stop can
    // go out on it either), and the heartbeat consumer is disarmed with it.
    raise(kBusFault);
  }
}

GripperResult GripperDriver::refuse(Error error, GripperResult result) {
  last_error_ = error;
  return result;
}

GripperResult GripperDriver::command_move(int32_t target, TimePoint observed_at, bool closing,
                                          uint16_t force) {
  const TimePoint now = clock_.now();
  if (phase_ != Phase::kOperational) return refuse(Error::kNotReady, GripperResult::kNotReady);
  if (motion_.stage() == MotionCommand::Stage::kSettingForce) {
    return refuse(Error::kBusy, GripperResult::kBusy);
  }
  if (now - observed_at > config_.max_command_age || observed_at - now > config_.max_clock_skew) {
    return refuse(Error::kStaleCommand, GripperResult::kStale);
  }
  if (motion_.needs_edge()) send_rpdo(MotionCommand::kCwMoveAcked, motion_.target());
  if (motion_.request(target, closing ? std::optional<uint16_t>(force) : std::nullopt, now) !=
      Error::kNone) {
    return refuse(Error::kBusy, GripperResult::kBusy);
  }
  if (!closing) begin_move(now);
  return GripperResult::kAccepted;
}

void GripperDriver::begin_move(TimePoint now) {
  send_rpdo(MotionCommand::kCwMove, motion_.target());
  if (phase_ == Phase::kFault) return;
  motion_.setpoint_sent(now);
  supervisor_.arm_watchdog(now, actual_position_, motion_.target());
}

GripperResult GripperDriver::open(double width_m, TimePoint observed_at) {
  if (!std::isfinite(width_m))
    return refuse(Error::kInvalidArgument, GripperResult::kInvalidArgument);
  double w = width_m;
  if (w < config_.min_width_m || w > config_.max_width_m) {
    w = w < config_.min_width_m ? config_.min_width_m : config_.max_width_m;
    ++clamped_;
  }
  return command_move(config_.width_to_counts(w), observed_at, false, 0);
}

GripperResult GripperDriver::close(double force_n, TimePoint observed_at) {
  if (!std::isfinite(force_n) || force_n < 0.0) {
    return refuse(Error::kInvalidArgument, GripperResult::kInvalidArgument);
  }
  if (force_n > config_.max_force_n) ++clamped_;
  return command_move(config_.width_to_counts(config_.min_width_m), observed_at, true,
                      config_.force_to_permille(force_n));
}

GripperResult GripperDriver::stop() {
  if (!rpdo_ready_) return refuse(Error::kNotReady, GripperResult::kNotReady);
  send_rpdo(cia402::kCwQuickStop, actual_position_);
  if (phase_ == Phase::kFault || phase_ == Phase::kFaultReading) return GripperResult::kAccepted;
  phase_ = Phase::kEnabling;  // re-enable once the drive has stopped (switch on disabled)
  enabler_.begin_after_quick_stop(clock_.now());
  return GripperResult::kAccepted;
}

GripperResult GripperDriver::reset_fault() {
  if (phase_ != Phase::kFault && phase_ != Phase::kOffline) return GripperResult::kAccepted;
  if (phase_ == Phase::kOffline || need_full_bringup_) {
    return start() == Error::kNone ? GripperResult::kAccepted : GripperResult::kNotReady;
  }
  const TimePoint now = clock_.now();
  if ((last_controlword_ & cia402::kCwFaultReset) != 0)
    send_rpdo(cia402::kCwDisableVoltage, actual_position_);
  send_rpdo(cia402::kCwFaultReset, actual_position_);
  fault_ = GripperFault::kNone;
  fault_code_ = 0;
  last_error_ = Error::kNone;
  supervisor_.arm(now);
  phase_ = Phase::kEnabling;
  enabler_.begin_after_fault_reset(now);
  return GripperResult::kAccepted;
}

std::string GripperDriver::error_detail() const {
  char text[160];
  switch (last_error_) {
    case Error::kWrongDeviceType: {
      const uint32_t value = script_.refused_value();
      std::snprintf(text, sizeof text, "0x1000 = 0x%08X (profile %u, expected %u)",
                    static_cast<unsigned>(value), static_cast<unsigned>(value & 0xFFFFU),
                    static_cast<unsigned>(cia402::kProfile402));
      return text;
    }
    case Error::kModeNotAccepted:
      std::snprintf(text, sizeof text, "0x6061 = %d (expected %d)",
                    static_cast<int>(static_cast<int8_t>(script_.refused_value() & 0xFFU)),
                    static_cast<int>(cia402::kModeProfilePosition));
      return text;
    case Error::kSdoAbort: {
      const std::string meaning(sdo_abort_text(sdo_.abort_code()));
      int at =
          std::snprintf(text, sizeof text, "0x%04X:%02X aborted 0x%08X (%s)", sdo_.abort_index(),
                        sdo_.abort_sub(), sdo_.abort_code(), meaning.c_str());
      if (at > 0 && (sdo_.abort_index() != sdo_.index() || sdo_.abort_sub() != sdo_.sub())) {
        std::snprintf(text + at, sizeof text - static_cast<std::size_t>(at),
                      "; the request was 0x%04X:%02X", sdo_.index(), sdo_.sub());
      }
      return text;
    }
    case Error::kSdoTimeout:
      std::snprintf(
          text, sizeof text, "no answer to 0x%04X:%02X within %lld ms", sdo_.index(), sdo_.sub(),
          static_cast<long long>(
              std::chrono::duration_cast<std::chrono::milliseconds>(config_.sdo_timeout).count()));
      return text;
    default:
      return {};
  }
}

GripperState GripperDriver::state() const {
  GripperState s;
  switch (phase_) {
    case Phase::kOffline:
      s.mode = GripperMode::kOffline;
      break;
    case Phase::kConfiguring:
    case Phase::kEnabling:
      s.mode = GripperMode::kStarting;
      break;
    case Phase::kOperational:
      switch (motion_.stage()) {
        case MotionCommand::Stage::kIdle:
          s.mode = GripperMode::kIdle;
          break;
        case MotionCommand::Stage::kSettingForce:
        case MotionCommand::Stage::kAwaitAck:
        case MotionCommand::Stage::kAwaitReached:
          s.mode = GripperMode::kMoving;
          break;
        case MotionCommand::Stage::kHolding:
          s.mode = GripperMode::kHolding;
          break;
      }
      break;
    case Phase::kFaultReading:
    case Phase::kFault:
      s.mode = GripperMode::kFault;
      break;
  }
  s.width_m = config_.counts_to_width(actual_position_);
  s.object_held = s.mode == GripperMode::kHolding;
  s.fault = fault_;
  s.fault_code = fault_code_;
  return s;
}

}  // namespace edgegrasp::hal::canopen
