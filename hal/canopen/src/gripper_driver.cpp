#include "edgegrasp/hal/canopen/gripper_driver.hpp"

#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "edgegrasp/hal/canopen/emcy.hpp"
#include "edgegrasp/hal/canopen/nmt.hpp"

namespace edgegrasp::hal::canopen {
namespace {

using cia402::State;

constexpr uint16_t kCwMove =
    cia402::kCwEnableOperation | cia402::kCwNewSetpoint | cia402::kCwChangeImmediately;  // 0x003F
constexpr uint16_t kCwMoveAcked =
    cia402::kCwEnableOperation | cia402::kCwChangeImmediately;  // 0x002F
constexpr uint32_t kCanErrBusOff = 0x40;                        // linux/can/error.h CAN_ERR_BUSOFF
// Frames handled per poll: bounds the loop when a babbling node floods the bus.
constexpr int kMaxFramesPerPoll = 256;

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
      heartbeat_(config.node_id, config.heartbeat_consumer_time()),
      rpdo_(make_rpdo(config.node_id)),
      tpdo_(make_tpdo(config.node_id, config.tpdo_event_timer)) {}

Error GripperDriver::start() {
  if (!config_.validate().empty()) {
    last_error_ = Error::kInvalidConfig;
    return last_error_;
  }
  const TimePoint now = clock_.now();
  heartbeat_.disarm();
  rpdo_ready_ = false;
  fault_ = GripperFault::kNone;
  fault_code_ = 0;
  last_error_ = Error::kNone;
  fault_reset_pending_ = false;

  using K = ScriptStep::Kind;
  script_.clear();
  script_.push_back({K::kReadDeviceType, {cia402::kDeviceType, 0, 0, 0}});
  const auto hb_ms =
      std::chrono::duration_cast<std::chrono::milliseconds>(config_.heartbeat_period);
  script_.push_back(
      {K::kWrite, {cia402::kHeartbeatTime, 0, static_cast<uint32_t>(hb_ms.count()), 2}});
  for (const SdoWrite& w : pdo_configuration(rpdo_)) script_.push_back({K::kWrite, w});
  for (const SdoWrite& w : pdo_configuration(tpdo_)) script_.push_back({K::kWrite, w});
  script_.push_back({K::kWrite, {cia402::kModesOfOperation, 0, 1, 1}});
  script_.push_back({K::kReadMode, {cia402::kModesDisplay, 0, 0, 0}});
  script_.push_back({K::kWrite, {cia402::kProfileVelocity, 0, config_.velocity_counts_per_s(), 4}});
  script_.push_back({K::kReadPosition, {cia402::kPositionActual, 0, 0, 0}});
  script_pos_ = 0;

  // The device type is read before anything is sent that changes the node (SDO works in
  // pre-operational and operational alike): a node that is not ours is left exactly as it was.
  // NMT pre-operational follows once 0x1000 says CiA 402 (step_script).
  phase_ = Phase::kConfiguring;
  need_full_bringup_ = false;
  step_script(now);
  return last_error_ == Error::kBusError ? Error::kBusError : Error::kNone;
}

Error GripperDriver::poll(TimePoint now) {
  error_this_poll_ = Error::kNone;
  if (!tx_.flush() && phase_ != Phase::kOffline) {
    raise(Error::kBusError, GripperFault::kCommunicationLost, 0, now, false);
  }
  CanFrame frame;
  for (int i = 0; i < kMaxFramesPerPoll; ++i) {
    const CanResult r = tx_.bus().receive(frame);
    if (r != CanResult::kOk) {
      if (r == CanResult::kDown && phase_ != Phase::kOffline && phase_ != Phase::kFault) {
        raise(Error::kBusError, GripperFault::kCommunicationLost, 0, now, false);
      }
      break;
    }
    handle_frame(frame, now);
  }
  sdo_.poll(now);
  switch (phase_) {
    case Phase::kConfiguring:
      step_script(now);
      break;
    case Phase::kSettingForce:
      if (sdo_.status() == SdoClient::Status::kDone) {
        sdo_.clear();
        begin_move(now);
      } else if (sdo_.status() == SdoClient::Status::kFailed) {
        sdo_.clear();
        raise(sdo_.error(),
              sdo_.error() == Error::kSdoTimeout ? GripperFault::kTimeout
                                                 : GripperFault::kConfiguration,
              0, now, false);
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

void GripperDriver::handle_frame(const CanFrame& frame, TimePoint now) {
  if (frame.error()) {
    if ((frame.id & kCanErrBusOff) != 0 && phase_ != Phase::kOffline) {
      raise(Error::kBusError, GripperFault::kCommunicationLost, 0, now, false);
      need_full_bringup_ = true;
    }
    return;
  }
  if (sdo_.on_frame(frame)) return;
  if (const auto hb = heartbeat_.on_frame(frame, now)) {
    const bool running = rpdo_ready_ && phase_ != Phase::kFault && phase_ != Phase::kFaultReading;
    if (*hb == NmtState::kBootUp && phase_ != Phase::kOffline && phase_ != Phase::kConfiguring) {
      raise(Error::kNodeStateChanged, GripperFault::kCommunicationLost, 0, now, false);
      need_full_bringup_ = true;
    } else if (running && *hb != NmtState::kOperational) {
      raise(Error::kNodeStateChanged, GripperFault::kCommunicationLost, 0, now, true);
      need_full_bringup_ = true;
    }
    return;
  }
  if (const auto emcy = parse_emcy(frame, config_.node_id)) {
    if (emcy->error_code != kEmcyNoError && phase_ != Phase::kFault &&
        phase_ != Phase::kFaultReading && phase_ != Phase::kOffline) {
      raise(Error::kEmergency, GripperFault::kEmergency, emcy->error_code, now, true);
    }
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
  const State state = cia402::decode_state(sw);
  if (phase_ == Phase::kOffline || phase_ == Phase::kConfiguring || phase_ == Phase::kFault ||
      phase_ == Phase::kFaultReading) {
    return;
  }
  if (state == State::kFault || state == State::kFaultReactionActive) {
    if (phase_ == Phase::kEnabling && fault_reset_pending_) return;  // reset not yet effective
    // The drive has already removed power; the quick stop keeps it from re-enabling on its own.
    raise(Error::kDriveFault, GripperFault::kDrive, 0, now, true);
    if (sdo_.status() != SdoClient::Status::kBusy &&
        sdo_.upload(cia402::kErrorCode, 0, now) == Error::kNone) {
      phase_ = Phase::kFaultReading;
    }
    return;
  }
  fault_reset_pending_ = false;
  if (phase_ == Phase::kEnabling) {
    step_enabling(now);
    return;
  }
  if (state != State::kOperationEnabled) {
    raise(Error::kDriveDisabled, GripperFault::kDrive, 0, now, true);
    return;
  }
  if (phase_ == Phase::kAwaitAck && (sw & cia402::kSwSetpointAck) != 0) {
    phase_ = Phase::kAwaitReached;  // first: a refused answer's fault must stay
    send_rpdo(kCwMoveAcked, move_target_);
  } else if (phase_ == Phase::kAwaitReached && (sw & cia402::kSwSetpointAck) == 0 &&
             (sw & cia402::kSwTargetReached) != 0) {
    phase_ = (sw & cia402::kSwObjectHeld) != 0 ? Phase::kHolding : Phase::kIdle;
  }
}

void GripperDriver::step_script(TimePoint now) {
  using K = ScriptStep::Kind;
  if (sdo_.status() == SdoClient::Status::kBusy) return;
  if (sdo_.status() == SdoClient::Status::kFailed) {
    const Error e = sdo_.error();
    sdo_.clear();
    need_full_bringup_ = true;
    raise(e, e == Error::kSdoTimeout ? GripperFault::kTimeout : GripperFault::kConfiguration, 0,
          now, false);
    return;
  }
  if (sdo_.status() == SdoClient::Status::kDone) {
    const ScriptStep& done = script_[script_pos_];
    const uint32_t value = sdo_.value();
    sdo_.clear();
    if (done.kind == K::kReadDeviceType && (value & 0xFFFFU) != cia402::kProfile402) {
      need_full_bringup_ = true;
      refused_value_ = value;
      raise(Error::kWrongDeviceType, GripperFault::kConfiguration, 0, now, false);
      return;
    }
    // Ours: stop its PDOs while the mapping changes (CiA 301 allows PDO remapping only with the
    // PDO invalid; pre-operational also stops a running node acting on stale RPDOs).
    if (done.kind == K::kReadDeviceType &&
        !tx_.send(nmt_frame(NmtCommand::kEnterPreOperational, config_.node_id))) {
      raise(Error::kBusError, GripperFault::kCommunicationLost, 0, now, false);
      return;
    }
    if (done.kind == K::kReadMode &&
        static_cast<int8_t>(value & 0xFFU) != cia402::kModeProfilePosition) {
      need_full_bringup_ = true;
      refused_value_ = value;
      raise(Error::kModeNotAccepted, GripperFault::kConfiguration, 0, now, false);
      return;
    }
    if (done.kind == K::kReadPosition) actual_position_ = static_cast<int32_t>(value);
    ++script_pos_;
  }
  if (script_pos_ < script_.size()) {
    const ScriptStep& step = script_[script_pos_];
    const Error e = step.kind == K::kWrite ? sdo_.download(step.sdo.index, step.sdo.sub,
                                                           step.sdo.value, step.sdo.size, now)
                                           : sdo_.upload(step.sdo.index, step.sdo.sub, now);
    if (e != Error::kNone) raise(e, GripperFault::kCommunicationLost, 0, now, false);
    return;
  }
  if (!tx_.send(nmt_frame(NmtCommand::kStart, config_.node_id))) {
    raise(Error::kBusError, GripperFault::kCommunicationLost, 0, now, false);
    return;
  }
  rpdo_ready_ = true;
  heartbeat_.arm(now);
  phase_ = Phase::kEnabling;
  phase_deadline_ = now + config_.state_timeout;
  enable_sent_for_ = 0xFFFF;
}

void GripperDriver::step_enabling(TimePoint now) {
  const State state = cia402::decode_state(statusword_);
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
      phase_ = Phase::kIdle;
      move_target_ = actual_position_;
      return;
    default:
      return;  // not ready / quick stop active: the drive moves on by itself
  }
  const uint16_t bits = cia402::state_bits(state);
  if (bits == enable_sent_for_) return;  // already answered this state; TPDO refresh only
  enable_sent_for_ = bits;
  send_rpdo(command, actual_position_);
  phase_deadline_ = now + config_.state_timeout;
}

void GripperDriver::check_timers(TimePoint now) {
  if (heartbeat_.poll_lost(now)) {
    heartbeat_.disarm();
    need_full_bringup_ = true;
    raise(Error::kHeartbeatLost, GripperFault::kCommunicationLost, 0, now, true);
    return;
  }
  if (phase_ == Phase::kEnabling && now >= phase_deadline_) {
    raise(Error::kStateTimeout, GripperFault::kTimeout, 0, now, false);
  } else if (phase_ == Phase::kAwaitAck && now >= phase_deadline_) {
    raise(Error::kSetpointTimeout, GripperFault::kTimeout, 0, now, true);
  } else if ((phase_ == Phase::kAwaitAck || phase_ == Phase::kAwaitReached) &&
             now >= motion_deadline_) {
    raise(Error::kMotionTimeout, GripperFault::kMotionTimeout, 0, now, true);
  }
}

void GripperDriver::raise(Error error, GripperFault fault, uint16_t code, TimePoint /*now*/,
                          bool quick_stop) {
  error_this_poll_ = error;
  last_error_ = error;
  if (quick_stop && rpdo_ready_) send_rpdo(cia402::kCwQuickStop, actual_position_);
  fault_ = fault;
  fault_code_ = code;
  phase_ = Phase::kFault;
  // A lost or rebooted node is not supervised further until bring-up re-arms the consumer.
  if (fault == GripperFault::kCommunicationLost) heartbeat_.disarm();
}

void GripperDriver::send_rpdo(uint16_t controlword, int32_t target) {
  const std::array<uint32_t, 2> v{controlword, static_cast<uint32_t>(target)};
  last_controlword_ = controlword;
  if (!tx_.send(pack_pdo(rpdo_.cob_id(), rpdo_.entries, v))) {
    // The one fault path: a bus that refuses the frame is lost communication (no quick stop can
    // go out on it either), and the heartbeat consumer is disarmed with it.
    raise(Error::kBusError, GripperFault::kCommunicationLost, 0, clock_.now(), false);
  }
}

GripperResult GripperDriver::refuse(Error error, GripperResult result) {
  last_error_ = error;
  return result;
}

GripperResult GripperDriver::command_move(int32_t target, TimePoint observed_at, bool closing,
                                          uint16_t force) {
  const TimePoint now = clock_.now();
  switch (phase_) {
    case Phase::kIdle:
    case Phase::kHolding:
    case Phase::kAwaitAck:
    case Phase::kAwaitReached:
      break;
    case Phase::kSettingForce:
      return refuse(Error::kBusy, GripperResult::kBusy);
    default:
      return refuse(Error::kNotReady, GripperResult::kNotReady);
  }
  if (now - observed_at > config_.max_command_age || observed_at - now > config_.max_clock_skew) {
    return refuse(Error::kStaleCommand, GripperResult::kStale);
  }
  if (phase_ == Phase::kAwaitAck) send_rpdo(kCwMoveAcked, move_target_);  // bit 4 needs an edge
  move_target_ = target;
  if (closing) {
    if (sdo_.download(cia402::kMaxTorque, 0, force, 2, now) != Error::kNone) {
      return refuse(Error::kBusy, GripperResult::kBusy);
    }
    phase_ = Phase::kSettingForce;
  } else {
    begin_move(now);
  }
  return GripperResult::kAccepted;
}

void GripperDriver::begin_move(TimePoint now) {
  send_rpdo(kCwMove, move_target_);
  if (phase_ == Phase::kFault) return;
  phase_ = Phase::kAwaitAck;
  phase_deadline_ = now + config_.state_timeout;
  // Watchdog: 1.5 x the nominal travel time plus a fixed margin.
  const double distance = std::abs(static_cast<double>(move_target_) - actual_position_);
  const double seconds = 1.5 * distance / static_cast<double>(config_.velocity_counts_per_s());
  motion_deadline_ = now +
                     std::chrono::duration_cast<Duration>(std::chrono::duration<double>(seconds)) +
                     config_.motion_margin;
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
  phase_deadline_ = clock_.now() + config_.state_timeout;
  enable_sent_for_ = 0xFFFF;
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
  fault_reset_pending_ = true;
  heartbeat_.arm(now);
  phase_ = Phase::kEnabling;
  phase_deadline_ = now + config_.state_timeout;
  enable_sent_for_ = 0xFFFF;
  return GripperResult::kAccepted;
}

std::string GripperDriver::error_detail() const {
  char text[160];
  switch (last_error_) {
    case Error::kWrongDeviceType:
      std::snprintf(text, sizeof text, "0x1000 = 0x%08X (profile %u, expected %u)",
                    static_cast<unsigned>(refused_value_),
                    static_cast<unsigned>(refused_value_ & 0xFFFFU),
                    static_cast<unsigned>(cia402::kProfile402));
      return text;
    case Error::kModeNotAccepted:
      std::snprintf(text, sizeof text, "0x6061 = %d (expected %d)",
                    static_cast<int>(static_cast<int8_t>(refused_value_ & 0xFFU)),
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
    case Phase::kIdle:
      s.mode = GripperMode::kIdle;
      break;
    case Phase::kSettingForce:
    case Phase::kAwaitAck:
    case Phase::kAwaitReached:
      s.mode = GripperMode::kMoving;
      break;
    case Phase::kHolding:
      s.mode = GripperMode::kHolding;
      break;
    case Phase::kFaultReading:
    case Phase::kFault:
      s.mode = GripperMode::kFault;
      break;
  }
  s.width_m = config_.counts_to_width(actual_position_);
  s.object_held = phase_ == Phase::kHolding;
  s.fault = fault_;
  s.fault_code = fault_code_;
  return s;
}

}  // namespace edgegrasp::hal::canopen
