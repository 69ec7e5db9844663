// The fixed 24-byte frame header (SPEC.md §3).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

#include "edgegrasp/protocol/error_code.hpp"

namespace edgegrasp::protocol {

inline constexpr std::size_t kHeaderSize = 24;
inline constexpr std::array<std::uint8_t, 4> kMagic = {'E', 'G', 'R', 'P'};
inline constexpr std::uint8_t kFramingVersion = 1;

struct Header {
  std::uint8_t type = 0;
  std::uint16_t flags = 0;
  std::uint32_t seq = 0;
  std::uint32_t payload_length = 0;
  std::uint32_t payload_crc = 0;
};

// Writes the header (computing the header CRC) into exactly kHeaderSize bytes.
void write_header(const Header& h, std::span<std::uint8_t, kHeaderSize> out);

// Checks magic, framing version, header CRC, type, flags and the length against `max_payload`,
// in that order, and fills `out`. Returns kOk or the first failing check.
ErrorCode read_header(std::span<const std::uint8_t, kHeaderSize> in, std::uint32_t max_payload,
                      Header& out);

}  // namespace edgegrasp::protocol
