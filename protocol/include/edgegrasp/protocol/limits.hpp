// Size limits a receiver enforces before it allocates (SPEC.md §4).
#pragma once

#include <cstddef>
#include <cstdint>

namespace edgegrasp::protocol {

// Absolute ceilings of protocol v1; a receiver's configured limits may only be lower.
inline constexpr std::uint32_t kMaxPayloadCeiling = 16u * 1024u * 1024u;  // 16 MiB
inline constexpr std::size_t kMaxDeviceIdLength = 64;
inline constexpr std::size_t kMaxReasonLength = 256;      // HELLO_ACK.reason
inline constexpr std::size_t kMaxErrorTextLength = 1024;  // ERROR.text
inline constexpr std::size_t kMaxGrasps = 1024;           // GRASPS.count
inline constexpr std::uint16_t kMaxTensorDim = 8192;      // every FRAME shape and image dimension

struct Limits {
  // Largest payload this receiver accepts. 4 MiB holds a 1280x720 RAW frame (2.76 MB) and any
  // latent or JPEG the edge sends; the server announces its own value in HELLO_ACK.
  std::uint32_t max_payload = 4u * 1024u * 1024u;
};

}  // namespace edgegrasp::protocol
