#pragma once
// PDO mapping (CiA 301 §7.4.8): which objects a PDO carries and how they are packed, and the SDO
// writes that configure a PDO on the node (disable, map, set type/timer, enable).
#include <cstdint>
#include <span>
#include <vector>

#include "edgegrasp/hal/can_frame.hpp"

namespace edgegrasp::hal::canopen {

struct PdoEntry {
  uint16_t index = 0;
  uint8_t sub = 0;
  uint8_t bits = 0;  ///< 8, 16 or 32
  /// The mapping object value 0xIIIISSLL.
  constexpr uint32_t encoded() const {
    return (uint32_t{index} << 16) | (uint32_t{sub} << 8) | bits;
  }
  static constexpr PdoEntry decode(uint32_t v) {
    return {static_cast<uint16_t>(v >> 16), static_cast<uint8_t>(v >> 8), static_cast<uint8_t>(v)};
  }
};

/// One SDO download of a configuration sequence.
struct SdoWrite {
  uint16_t index = 0;
  uint8_t sub = 0;
  uint32_t value = 0;
  uint8_t size = 0;
};

enum class PdoDirection : uint8_t { kReceive, kTransmit };  ///< RPDO (to node) / TPDO (from node)

struct PdoConfig {
  PdoDirection direction = PdoDirection::kReceive;
  uint8_t number = 1;  ///< 1..4 (predefined connection set)
  uint8_t node = 1;
  uint8_t transmission_type = 0xFF;  ///< 0xFF: event-driven (manufacturer/profile specific)
  uint16_t event_timer_ms = 0;       ///< TPDO only: periodic send even without change; 0 = off
  std::vector<PdoEntry> entries;

  uint32_t cob_id() const;               ///< 0x200/0x180 + 0x100*(n-1) + node
  uint16_t communication_index() const;  ///< 0x1400/0x1800 + n - 1
  uint16_t mapping_index() const;        ///< 0x1600/0x1A00 + n - 1
  std::size_t bytes() const;             ///< payload size; <= 8 for a valid mapping
};

/// The SDO writes, in CiA 301 order: COB-ID invalid, mapping count 0, entries, count, type,
/// (event timer), COB-ID valid.
std::vector<SdoWrite> pdo_configuration(const PdoConfig& pdo);

/// Packs `values` (one per entry, truncated to the entry's width) little-endian into a frame.
CanFrame pack_pdo(uint32_t cob_id, std::span<const PdoEntry> entries,
                  std::span<const uint32_t> values);
/// Unpacks a PDO payload; false if the frame is shorter than the mapping.
bool unpack_pdo(const CanFrame& frame, std::span<const PdoEntry> entries,
                std::span<uint32_t> values);

}  // namespace edgegrasp::hal::canopen
