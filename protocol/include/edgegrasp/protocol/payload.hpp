// Payload layouts of the v1 messages (SPEC.md §5): validation, serialisation, deserialisation.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "edgegrasp/protocol/error_code.hpp"
#include "edgegrasp/protocol/messages.hpp"

namespace edgegrasp::protocol {

struct FieldCheck {
  ErrorCode code = ErrorCode::kOk;  // kOk or kBadField
  std::string detail;               // which field and why, for logs and ERROR.text
  explicit operator bool() const { return code == ErrorCode::kOk; }
};

// Every field rule of SPEC.md §5, as a receiver applies it.
FieldCheck validate(const Message& m);

// Appends the payload bytes of `m` (not validated here; see encode()).
void write_payload(const Message& m, std::vector<std::uint8_t>& out);

// Parses a payload of message type `type` into `out` and validates it. The payload must be
// consumed exactly: trailing bytes are a bad field.
FieldCheck read_payload(MessageType type, std::span<const std::uint8_t> payload, Message& out);

}  // namespace edgegrasp::protocol
