#pragma once
// The gripper's process data, in one table: which objects RPDO1/TPDO1 carry (in mapping order,
// packed little-endian from bit 0), with the names, signedness, scale and unit a bus monitor
// shows. hal::canopen::GripperDriver configures exactly this mapping during bring-up
// (tests/data/hal_hil/bringup.frames; driver_emulator_test checks the emulator's 0x1600/0x1A00
// against this table after bring-up), the emulator's default mapping starts with the first entry
// of each, and the DBC (dbc.hpp, hal/emulator/edgegrasp-gripper.dbc) is written from it.
#include <array>
#include <cstdint>
#include <span>

#include "edgegrasp/hal/canopen/cia402.hpp"
#include "edgegrasp/hal/canopen/pdo_mapping.hpp"
#include "edgegrasp/hal/canopen/protocol.hpp"

namespace edgegrasp::hal::emulator {

struct PdoSignal {
  uint16_t index = 0;
  uint8_t sub = 0;
  uint8_t bits = 0;  ///< 8, 16 or 32
  bool is_signed = false;
  double scale = 1.0;  ///< physical = raw * scale + offset
  double offset = 0.0;
  const char* unit = "";
  const char* name = "";     ///< DBC signal name (C identifier)
  const char* comment = "";  ///< no double quotes
  constexpr canopen::PdoEntry entry() const { return {index, sub, bits}; }
};

struct PdoLayout {
  canopen::PdoDirection direction = canopen::PdoDirection::kReceive;
  uint8_t number = 1;
  const char* name = "";  ///< DBC message name
  std::span<const PdoSignal> signals;
  constexpr uint32_t cob_id(uint8_t node) const {
    return (direction == canopen::PdoDirection::kReceive ? canopen::kCobRpdo1
                                                         : canopen::kCobTpdo1) +
           0x100U * (number - 1U) + node;
  }
  constexpr uint8_t bytes() const {
    unsigned b = 0;
    for (const PdoSignal& s : signals) b += s.bits;
    return static_cast<uint8_t>(b / 8);
  }
};

/// Position objects are in counts; GripperConfig's default is 1 count = 1 µm (0 = jaws closed).
inline constexpr double kMmPerCount = 0.001;

inline constexpr std::array<PdoSignal, 2> kRpdo1Signals{{
    {canopen::cia402::kControlword, 0, 16, false, 1.0, 0.0, "", "Controlword",
     "0x6040 CiA 402 controlword: bits 0-3 and 7 select the state transition, bit 4 new "
     "set-point, bit 5 change immediately, bit 8 halt"},
    {canopen::cia402::kTargetPosition, 0, 32, true, kMmPerCount, 0.0, "mm", "TargetPosition",
     "0x607A target position, counts (1 count = 1 um jaw width by default)"},
}};

inline constexpr std::array<PdoSignal, 2> kTpdo1Signals{{
    {canopen::cia402::kStatusword, 0, 16, false, 1.0, 0.0, "", "Statusword",
     "0x6041 CiA 402 statusword: bits 0-6 drive state, 7 warning, 9 remote, 10 target reached, "
     "11 internal limit, 12 set-point acknowledge, 13 following error, 14 object held"},
    {canopen::cia402::kPositionActual, 0, 32, true, kMmPerCount, 0.0, "mm", "PositionActual",
     "0x6064 position actual value, counts (1 count = 1 um jaw width by default)"},
}};

inline constexpr std::array<PdoLayout, 2> kGripperPdos{{
    {canopen::PdoDirection::kReceive, 1, "RPDO1", kRpdo1Signals},
    {canopen::PdoDirection::kTransmit, 1, "TPDO1", kTpdo1Signals},
}};

}  // namespace edgegrasp::hal::emulator
