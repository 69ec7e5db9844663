// The CRC-32C of a frame header's first 20 bytes (internal to the library): what read_header()
// compares with the header's CRC field, for every frame.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>

namespace edgegrasp::protocol::detail {

inline constexpr std::size_t kCrcHeaderBytes = 20;

// Equals crc32c(bytes), with no dispatch on the length.
std::uint32_t crc32c_header(std::span<const std::uint8_t, kCrcHeaderBytes> bytes);

}  // namespace edgegrasp::protocol::detail
