// Serialises messages into frames (header + payload) ready for the wire.
#pragma once

#include <cstdint>
#include <vector>

#include "edgegrasp/protocol/messages.hpp"

namespace edgegrasp::protocol {

// Appends one frame to `out` (reuse `out` across calls: no allocation once it has grown).
// Throws std::invalid_argument when the message breaks a field rule of SPEC.md §5: a sender
// never puts a frame on the wire that the receiver would refuse.
void encode(const Envelope& envelope, std::vector<std::uint8_t>& out);

// Convenience: one frame in a fresh buffer.
std::vector<std::uint8_t> encode(const Envelope& envelope);

}  // namespace edgegrasp::protocol
