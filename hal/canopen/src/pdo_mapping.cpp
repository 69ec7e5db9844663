#include "edgegrasp/hal/canopen/pdo_mapping.hpp"

#include "edgegrasp/hal/canopen/protocol.hpp"

namespace edgegrasp::hal::canopen {

uint32_t PdoConfig::cob_id() const {
  const uint32_t base = direction == PdoDirection::kReceive ? kCobRpdo1 : kCobTpdo1;
  return base + 0x100U * (number - 1U) + node;
}

uint16_t PdoConfig::communication_index() const {
  return static_cast<uint16_t>((direction == PdoDirection::kReceive ? 0x1400 : 0x1800) + number -
                               1);
}

uint16_t PdoConfig::mapping_index() const {
  return static_cast<uint16_t>((direction == PdoDirection::kReceive ? 0x1600 : 0x1A00) + number -
                               1);
}

std::size_t PdoConfig::bytes() const {
  std::size_t bits = 0;
  for (const PdoEntry& e : entries) bits += e.bits;
  return bits / 8;
}

std::vector<SdoWrite> pdo_configuration(const PdoConfig& pdo) {
  const uint16_t comm = pdo.communication_index();
  const uint16_t map = pdo.mapping_index();
  std::vector<SdoWrite> writes;
  writes.push_back({comm, 1, kPdoCobIdInvalid | pdo.cob_id(), 4});
  writes.push_back({map, 0, 0, 1});
  for (std::size_t i = 0; i < pdo.entries.size(); ++i) {
    writes.push_back({map, static_cast<uint8_t>(i + 1), pdo.entries[i].encoded(), 4});
  }
  writes.push_back({map, 0, static_cast<uint32_t>(pdo.entries.size()), 1});
  writes.push_back({comm, 2, pdo.transmission_type, 1});
  if (pdo.direction == PdoDirection::kTransmit) writes.push_back({comm, 5, pdo.event_timer_ms, 2});
  writes.push_back({comm, 1, pdo.cob_id(), 4});
  return writes;
}

CanFrame pack_pdo(uint32_t cob_id, std::span<const PdoEntry> entries,
                  std::span<const uint32_t> values) {
  CanFrame frame = CanFrame::make(cob_id, {});
  std::size_t at = 0;
  for (std::size_t i = 0; i < entries.size() && i < values.size(); ++i) {
    const std::size_t n = entries[i].bits / 8U;
    if (at + n > CanFrame::kMaxLen) break;
    for (std::size_t b = 0; b < n; ++b)
      frame.data[at + b] = static_cast<uint8_t>(values[i] >> (8 * b));
    at += n;
  }
  frame.len = static_cast<uint8_t>(at);
  return frame;
}

bool unpack_pdo(const CanFrame& frame, std::span<const PdoEntry> entries,
                std::span<uint32_t> values) {
  std::size_t at = 0;
  for (std::size_t i = 0; i < entries.size() && i < values.size(); ++i) {
    const std::size_t n = entries[i].bits / 8U;
    if (at + n > frame.len) return false;
    uint32_t v = 0;
    for (std::size_t b = 0; b < n; ++b) v |= static_cast<uint32_t>(frame.data[at + b]) << (8 * b);
    values[i] = v;
    at += n;
  }
  return true;
}

}  // namespace edgegrasp::hal::canopen
