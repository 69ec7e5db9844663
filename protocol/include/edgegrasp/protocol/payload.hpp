// Payload layouts of the v1 messages (SPEC.md §5): validation, serialisation, deserialisation.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "edgegrasp/protocol/error_code.hpp"
#include "edgegrasp/protocol/message_view.hpp"
#include "edgegrasp/protocol/messages.hpp"

namespace edgegrasp::protocol {

struct FieldCheck {
  ErrorCode code = ErrorCode::kOk;  // kOk or kBadField
  std::string detail;               // which field and why, for logs and ERROR.text
  explicit operator bool() const { return code == ErrorCode::kOk; }
};

// Every field rule of SPEC.md §5, as a receiver applies it.
FieldCheck validate(const MessageView& m);
FieldCheck validate(const Message& m);

// The payload's size in bytes: what write_payload() writes.
std::size_t payload_size(const MessageView& m);

// Writes the payload bytes of `m` into `out`, which holds exactly payload_size(m) bytes (not
// validated here; see encode()).
void write_payload(const MessageView& m, std::span<std::uint8_t> out);
// Convenience: appends them to `out`.
void write_payload(const Message& m, std::vector<std::uint8_t>& out);

// Parses a payload of message type `type` into `out` and validates it, without copying: strings
// and FRAME data are views into `payload`; GRASPS are decoded into `grasps` (reuse it: no
// allocation once it has grown) and viewed there. The payload must be consumed exactly:
// trailing bytes are a bad field.
FieldCheck read_payload(MessageType type, std::span<const std::uint8_t> payload, MessageView& out,
                        std::vector<Grasp>& grasps);
// Convenience: into an owning message.
FieldCheck read_payload(MessageType type, std::span<const std::uint8_t> payload, Message& out);

}  // namespace edgegrasp::protocol
