#pragma once
// The CiA 402 slave side of a parallel gripper in profile position mode: the power state machine
// driven by the controlword, set-point handshake, and a motion model with finite speed that stalls
// when the jaws close on an object ("object held", statusword bit 14).
#include <cstdint>

#include "edgegrasp/hal/canopen/cia402.hpp"
#include "edgegrasp/hal/clock.hpp"

namespace edgegrasp::hal::emulator {

struct DriveLimits {
  int32_t min_position = 0;       ///< counts; jaws fully closed
  int32_t max_position = 100000;  ///< counts; jaws fully open
};

class DriveModel {
 public:
  explicit DriveModel(DriveLimits limits, int32_t start_position)
      : limits_(limits), position_(start_position), exact_position_(start_position) {}

  /// Applies a controlword (from an RPDO or an SDO write).
  void write_controlword(uint16_t cw, int32_t target_position);
  /// Advances the motion to `now` at `velocity` counts/s.
  void tick(TimePoint now, uint32_t velocity);
  /// Drive fault (over-current, ...): Fault state, motion stops.
  void inject_fault(uint16_t error_code);
  /// Quick stop from outside (NMT left operational): like controlword quick stop.
  void quick_stop();
  /// Power-on reset of the drive part.
  void reset(int32_t position);

  /// Position (counts) at which closing stalls; nullopt-like: <= min_position means no object.
  void set_object_position(int32_t position) { object_position_ = position; }
  int32_t object_position() const { return object_position_; }

  uint16_t statusword() const;
  canopen::cia402::State state() const { return state_; }
  int32_t position() const { return position_; }
  int32_t target() const { return target_; }
  uint16_t error_code() const { return error_code_; }
  bool held() const { return held_; }
  /// Set once when a fault reset cleared a fault (the node then sends EMCY 0x0000).
  bool take_fault_cleared() {
    const bool v = fault_cleared_;
    fault_cleared_ = false;
    return v;
  }

 private:
  DriveLimits limits_;
  canopen::cia402::State state_ = canopen::cia402::State::kSwitchOnDisabled;
  uint16_t last_cw_ = 0;
  int32_t position_;
  double exact_position_;
  int32_t target_ = 0;
  int32_t object_position_ = -1;
  bool moving_ = false;
  bool setpoint_ack_ = false;
  bool target_reached_ = true;
  bool internal_limit_ = false;
  bool held_ = false;
  bool halted_ = false;
  bool fault_cleared_ = false;
  uint16_t error_code_ = 0;
  TimePoint last_tick_{};
  bool ticked_ = false;
};

}  // namespace edgegrasp::hal::emulator
