#pragma once
// Configuration of a CANopen CiA 402 parallel gripper: node, units, limits and timing.
#include <chrono>
#include <cstdint>
#include <string>

#include "edgegrasp/hal/clock.hpp"

namespace edgegrasp::hal::canopen {

struct GripperConfig {
  uint8_t node_id = 10;

  // Units: position counts = round((width_m - width_at_zero_m) * counts_per_m). The default is
  // 1 count = 1 µm, with position 0 = jaws closed.
  double counts_per_m = 1e6;
  double width_at_zero_m = 0.0;

  // Limits every command is clamped to.
  double min_width_m = 0.0;
  double max_width_m = 0.085;
  double max_force_n = 100.0;
  /// The force that 0x6072 = 1000 per mille means (the drive's rated force).
  double rated_force_n = 200.0;
  /// Jaw speed written to 0x6081 at bring-up.
  double speed_m_s = 0.05;

  Duration heartbeat_period = std::chrono::milliseconds(100);  ///< written to the node's 0x1017
  /// The node is lost when no heartbeat arrived for 1.5 periods: with poll() at least every
  /// period/2 the quick stop goes out within 2 periods of the last heartbeat.
  Duration heartbeat_consumer_time() const { return heartbeat_period * 3 / 2; }
  Duration tpdo_event_timer = std::chrono::milliseconds(50);  ///< TPDO1 refresh without change
  Duration sdo_timeout = std::chrono::milliseconds(100);
  Duration state_timeout =
      std::chrono::milliseconds(500);  ///< each CiA 402 transition / set-point ack
  /// Command watchdog: a motion must finish within 1.5 x (distance / speed) + this margin.
  Duration motion_margin = std::chrono::milliseconds(500);
  /// Commands derived from observations older than this are refused.
  Duration max_command_age = std::chrono::milliseconds(500);
  /// Observations this far in the future (clock mismatch) are refused as well.
  Duration max_clock_skew = std::chrono::milliseconds(50);

  /// Empty when consistent, else the first problem ("max_width_m must exceed min_width_m").
  std::string validate() const;

  int32_t width_to_counts(double width_m) const;
  double counts_to_width(int32_t counts) const;
  uint32_t velocity_counts_per_s() const;
  /// Force in per mille of rated_force_n, after clamping to [0, max_force_n].
  uint16_t force_to_permille(double force_n) const;
};

}  // namespace edgegrasp::hal::canopen
