#pragma once
// hal::Gripper on a CANopen CiA 402 drive in profile position mode.
//
// Everything runs in poll(now), called by the control loop at least every heartbeat_period / 2:
// it drains the bus (frames are only copied there), advances SDO transfers, the bring-up and the
// CiA 402 state machine, and checks heartbeat, watchdog and set-point timeouts.
//
// A thin composition of four parts, each owning one concern:
// - BringUpScript (start()): SDO read 0x1000 (must be CiA 402; a node that is not is left
//   untouched); NMT pre-operational; 0x1017 heartbeat; RPDO1 = controlword 0x6040 + target 0x607A;
//   TPDO1 = statusword 0x6041 + actual 0x6064 (event driven, event timer); 0x6060 = 1 and 0x6061
//   checked; 0x6081 velocity; read 0x6064; NMT start;
// - Cia402Enabler: then shutdown / switch on / enable operation over RPDO1 as the statusword
//   advances;
// - MotionCommand: the force write before a close and the set-point handshake of each move;
// - Supervisor: heartbeat consumer, EMCY and the command watchdog.
// The parts report faults; raise() is the one place that acts on them.
//
// Safety: commands are clamped to the configured limits; a command whose observation is older
// than max_command_age is refused; fault, EMCY or heartbeat loss send a quick stop at once; a
// motion that outlives its watchdog is quick-stopped; reset_fault() clears drive faults with a
// fault reset (0x0080) and re-enables, and redoes the whole bring-up after communication loss.
#include <cstdint>
#include <string>

#include "edgegrasp/hal/can_bus.hpp"
#include "edgegrasp/hal/canopen/bringup_script.hpp"
#include "edgegrasp/hal/canopen/cia402.hpp"
#include "edgegrasp/hal/canopen/cia402_enabler.hpp"
#include "edgegrasp/hal/canopen/error.hpp"
#include "edgegrasp/hal/canopen/fault.hpp"
#include "edgegrasp/hal/canopen/gripper_config.hpp"
#include "edgegrasp/hal/canopen/motion_command.hpp"
#include "edgegrasp/hal/canopen/pdo_mapping.hpp"
#include "edgegrasp/hal/canopen/sdo_client.hpp"
#include "edgegrasp/hal/canopen/supervisor.hpp"
#include "edgegrasp/hal/canopen/transmitter.hpp"
#include "edgegrasp/hal/gripper.hpp"

namespace edgegrasp::hal::canopen {

class GripperDriver final : public Gripper {
 public:
  /// `config` must validate(); otherwise start() reports kInvalidConfig.
  GripperDriver(CanBus& bus, const Clock& clock, GripperConfig config);

  /// Begins bring-up (also after a fault). Progress and result through poll() and state().
  Error start();
  /// The control loop step. Returns the error raised during this call, kNone otherwise.
  Error poll(TimePoint now);

  GripperResult open(double width_m, TimePoint observed_at) override;
  GripperResult close(double force_n, TimePoint observed_at) override;
  GripperResult stop() override;
  GripperResult reset_fault() override;
  GripperState state() const override;

  /// The error behind the current fault or the last refused command.
  Error last_error() const { return last_error_; }
  uint32_t last_abort_code() const { return sdo_.abort_code(); }
  /// The index:sub the last SDO abort named (the node's, or ours for timeouts).
  uint16_t last_abort_index() const { return sdo_.abort_index(); }
  uint8_t last_abort_sub() const { return sdo_.abort_sub(); }
  /// The value read that made bring-up refuse the node: 0x1000 for kWrongDeviceType, 0x6061 for
  /// kModeNotAccepted.
  uint32_t refused_value() const { return script_.refused_value(); }
  /// last_error() with what was read or named, for people: "0x1000 = 0x00000191 (profile 401,
  /// expected 402)", "0x6081:00 aborted 0x06090030 (invalid value for parameter)"; empty when
  /// the error has no detail.
  std::string error_detail() const;
  cia402::State drive_state() const { return cia402::decode_state(statusword_); }
  uint16_t statusword() const { return statusword_; }
  int32_t actual_position() const { return actual_position_; }
  const GripperConfig& config() const { return config_; }
  /// Number of commands whose width or force was clamped to the limits.
  uint64_t clamped_commands() const { return clamped_; }

 private:
  enum class Phase : uint8_t {
    kOffline,
    kConfiguring,   // script_ runs
    kEnabling,      // enabler_ walks the CiA 402 state machine to Operation enabled
    kOperational,   // enabled; motion_ has the move
    kFaultReading,  // reading 0x603F after a drive fault
    kFault,
  };

  void raise(const Fault& fault);
  void send_rpdo(uint16_t controlword, int32_t target);
  void handle_frame(const CanFrame& frame, TimePoint now);
  void handle_tpdo(uint16_t sw, int32_t position, TimePoint now);
  void drive_fault(TimePoint now);
  void script_step(BringUpScript::Status status, TimePoint now);
  void check_timers(TimePoint now);
  Supervisor::Watch watch() const;
  GripperResult command_move(int32_t target, TimePoint observed_at, bool closing, uint16_t force);
  void begin_move(TimePoint now);
  GripperResult refuse(Error error, GripperResult result);

  Transmitter tx_;
  const Clock& clock_;
  GripperConfig config_;
  SdoClient sdo_;
  PdoConfig rpdo_;
  PdoConfig tpdo_;
  BringUpScript script_;
  Cia402Enabler enabler_;
  MotionCommand motion_;
  Supervisor supervisor_;

  Phase phase_ = Phase::kOffline;
  Error error_this_poll_ = Error::kNone;
  Error last_error_ = Error::kNone;
  GripperFault fault_ = GripperFault::kNone;
  uint16_t fault_code_ = 0;
  uint16_t statusword_ = 0;
  int32_t actual_position_ = 0;
  uint16_t last_controlword_ = 0;
  bool need_full_bringup_ = true;  // communication or configuration was lost
  bool rpdo_ready_ = false;        // RPDO1 is configured and the node operational
  uint64_t clamped_ = 0;
};

}  // namespace edgegrasp::hal::canopen
