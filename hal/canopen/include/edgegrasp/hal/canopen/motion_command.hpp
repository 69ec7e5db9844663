#pragma once
// One profile position move at a time (CiA 402 §12, profile position mode): before a close, the
// force limit 0x6072 by SDO; then the set-point handshake: controlword 0x3F (new set-point, change
// immediately) until statusword bit 12 acknowledges it, 0x2F then; the move ends when bit 12 is
// clear and target reached (bit 10) is set, holding when bit 14 says the jaws stalled on an object.
//
// It says which controlword to send with target(); the driver sends it on RPDO1 (and arms the
// command watchdog) and raises the faults it reports.
#include <cstdint>
#include <optional>

#include "edgegrasp/hal/canopen/cia402.hpp"
#include "edgegrasp/hal/canopen/fault.hpp"
#include "edgegrasp/hal/canopen/sdo_client.hpp"
#include "edgegrasp/hal/clock.hpp"

namespace edgegrasp::hal::canopen {

class MotionCommand {
 public:
  enum class Stage : uint8_t {
    kIdle,
    kSettingForce,  ///< SDO write of 0x6072 before a close
    kAwaitAck,      ///< new set-point sent, waiting for statusword bit 12
    kAwaitReached,  ///< bit 4 cleared, waiting for target reached
    kHolding,       ///< reached, stalled on an object
  };
  enum class Force : uint8_t { kBusy, kSet, kFailed };

  /// New set-point, change immediately, enabled (0x003F): the rising edge of bit 4 starts a move.
  static constexpr uint16_t kCwMove =
      cia402::kCwEnableOperation | cia402::kCwNewSetpoint | cia402::kCwChangeImmediately;
  /// The same with bit 4 low (0x002F): the answer to the acknowledgement.
  static constexpr uint16_t kCwMoveAcked =
      cia402::kCwEnableOperation | cia402::kCwChangeImmediately;

  /// `ack_timeout`: the drive must acknowledge a set-point within it.
  MotionCommand(SdoClient& sdo, Duration ack_timeout) : sdo_(sdo), ack_timeout_(ack_timeout) {}

  /// The drive was (re-)enabled standing at `position`: no move.
  void reset(int32_t position);
  /// True while a set-point is unacknowledged: a new one needs kCwMoveAcked with target() first,
  /// because the drive acts on the rising edge of bit 4.
  bool needs_edge() const { return stage_ == Stage::kAwaitAck; }
  /// Takes a new target. With `force` (per mille of rated torque) it starts the 0x6072 write
  /// (kSettingForce); without, the caller sends kCwMove with target() and calls setpoint_sent().
  /// kBusy: the SDO channel is taken, the stage is unchanged (the target is not).
  Error request(int32_t target, std::optional<uint16_t> force, TimePoint now);
  /// kCwMove with target() went out: waits for the acknowledgement.
  void setpoint_sent(TimePoint now);
  /// In kSettingForce, after the SDO client saw the poll's frames: kSet when the caller is to send
  /// the set-point now, kFailed with failure() when the node refused or did not answer.
  Force poll_force();
  /// The controlword to send with target() in answer to a statusword (Operation enabled), if any.
  std::optional<uint16_t> on_statusword(uint16_t statusword);
  /// kSetpointTimeout (quick stop) once an unacknowledged set-point is older than the timeout.
  Fault check_timeout(TimePoint now) const;

  Stage stage() const { return stage_; }
  /// A set-point is out and the move not finished (the command watchdog runs).
  bool moving() const { return stage_ == Stage::kAwaitAck || stage_ == Stage::kAwaitReached; }
  int32_t target() const { return target_; }
  /// Why the force write failed (poll_force() == kFailed).
  const Fault& failure() const { return failure_; }

 private:
  SdoClient& sdo_;
  Duration ack_timeout_;
  Stage stage_ = Stage::kIdle;
  int32_t target_ = 0;
  TimePoint ack_deadline_{};
  Fault failure_;
};

}  // namespace edgegrasp::hal::canopen
