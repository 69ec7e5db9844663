#pragma once
// Walks a CiA 402 drive to Operation enabled (CiA 402 §6.2, device control state machine):
// shutdown (0x06) from Switch on disabled, switch on (0x07) from Ready to switch on, enable
// operation (0x0F) from Switched on. Each state is answered once: TPDO refreshes of a state already
// answered send nothing. States the drive leaves by itself (Not ready to switch on, Quick stop
// active) are waited for. Each transition must happen within the state timeout.
//
// It says which controlword to send; the driver sends it on RPDO1.
#include <cstdint>

#include "edgegrasp/hal/canopen/fault.hpp"
#include "edgegrasp/hal/clock.hpp"

namespace edgegrasp::hal::canopen {

class Cia402Enabler {
 public:
  enum class Step : uint8_t {
    kWait,     ///< nothing to send: the drive moves on by itself, or this state was answered
    kCommand,  ///< send command()
    kEnabled,  ///< the drive is in Operation enabled
    kFault,    ///< the drive reports Fault or Fault reaction active (no fault reset pending)
  };

  explicit Cia402Enabler(Duration state_timeout) : timeout_(state_timeout) {}

  /// Starts walking from the next statusword on; the first transition is due within the timeout.
  void begin(TimePoint now);
  /// The same after a fault reset (0x0080) went out: Fault statuswords are the reset not having
  /// taken effect yet (kWait), until the drive reports any other state.
  void begin_after_fault_reset(TimePoint now);
  /// The same after a quick stop, keeping a fault reset that is still pending.
  void begin_after_quick_stop(TimePoint now);

  /// The answer to a statusword from the drive.
  Step on_statusword(uint16_t statusword, TimePoint now);
  /// The controlword of the last kCommand.
  uint16_t command() const { return command_; }
  /// kStateTimeout once the state timeout has passed since begin or the last command.
  Fault check_timeout(TimePoint now) const;
  bool fault_reset_pending() const { return fault_reset_pending_; }

 private:
  static constexpr uint16_t kNone = 0xFFFF;  // no state answered yet

  Duration timeout_;
  TimePoint deadline_{};
  uint16_t answered_ = kNone;  // state bits (cia402::state_bits) of the last state answered
  uint16_t command_ = 0;
  bool fault_reset_pending_ = false;
};

}  // namespace edgegrasp::hal::canopen
