// Serialises messages into frames (header + payload) ready for the wire.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "edgegrasp/protocol/message_view.hpp"
#include "edgegrasp/protocol/messages.hpp"

namespace edgegrasp::protocol {

// Bytes of the frame encode() writes for `m`: the header and the payload.
std::size_t encoded_size(const MessageView& m);

// Writes one frame into `out`, which holds exactly encoded_size(envelope.message) bytes: the
// caller owns the memory, nothing is allocated. Throws std::invalid_argument when the message
// breaks a field rule of SPEC.md §5 (a sender never puts a frame on the wire that the receiver
// would refuse), when the payload is above the 16 MiB ceiling, or when `out` has another size.
void encode(const EnvelopeView& envelope, std::span<std::uint8_t> out);

// Appends one frame to `out` (reuse `out` across calls: no allocation once it has grown);
// returns the frame's size. Same checks as above; `out` is unchanged when they fail.
std::size_t encode(const EnvelopeView& envelope, std::vector<std::uint8_t>& out);
void encode(const Envelope& envelope, std::vector<std::uint8_t>& out);

// Convenience: one frame in a fresh buffer.
std::vector<std::uint8_t> encode(const Envelope& envelope);

}  // namespace edgegrasp::protocol
