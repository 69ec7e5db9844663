// read_header() as an inline function (internal to the library), so the parser's per-frame
// header check compiles into its loop instead of a call chain.
#pragma once

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <span>

#include "crc32c_header.hpp"
#include "edgegrasp/protocol/error_code.hpp"
#include "edgegrasp/protocol/header.hpp"
#include "edgegrasp/protocol/messages.hpp"

namespace edgegrasp::protocol::detail {

inline constexpr std::size_t kHeaderCrcOffset = kCrcHeaderBytes;

template <typename T>
T load_header_field(std::span<const std::uint8_t, kHeaderSize> in, std::size_t at) {
  T v{};
  std::memcpy(&v, in.data() + at, sizeof(T));
  return v;
}

// See read_header() in header.hpp: the same checks in the same order.
inline ErrorCode read_header_inline(std::span<const std::uint8_t, kHeaderSize> in,
                                    std::uint32_t max_payload, Header& out) {
  if (!std::equal(kMagic.begin(), kMagic.end(), in.begin())) return ErrorCode::kBadMagic;
  if (in[4] != kFramingVersion) return ErrorCode::kUnsupportedVersion;
  if (crc32c_header(in.first<kHeaderCrcOffset>()) !=
      load_header_field<std::uint32_t>(in, kHeaderCrcOffset)) {
    return ErrorCode::kBadHeaderCrc;
  }
  out.type = in[5];
  out.flags = load_header_field<std::uint16_t>(in, 6);
  out.seq = load_header_field<std::uint32_t>(in, 8);
  out.payload_length = load_header_field<std::uint32_t>(in, 12);
  out.payload_crc = load_header_field<std::uint32_t>(in, 16);
  if (out.type < static_cast<std::uint8_t>(MessageType::kHello) ||
      out.type > static_cast<std::uint8_t>(MessageType::kBye)) {
    return ErrorCode::kBadType;
  }
  if (out.flags != 0) return ErrorCode::kBadFlags;
  if (out.payload_length > max_payload) return ErrorCode::kTooLarge;
  return ErrorCode::kOk;
}

}  // namespace edgegrasp::protocol::detail
