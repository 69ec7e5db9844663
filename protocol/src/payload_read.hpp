// The parser's allocation-free view of read_payload() (internal to the library): the same
// checks, with the reason a string literal instead of a std::string, so a payload that passes
// costs no string at all.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "edgegrasp/protocol/error_code.hpp"
#include "edgegrasp/protocol/grasp.hpp"
#include "edgegrasp/protocol/message_view.hpp"
#include "edgegrasp/protocol/messages.hpp"

namespace edgegrasp::protocol::detail {

struct Check {
  ErrorCode code = ErrorCode::kOk;  // kOk, kBadField, or kBadType for a type outside v1
  const char* reason = nullptr;     // a string literal when code != kOk
  explicit operator bool() const { return code == ErrorCode::kOk; }
};

// read_payload() (payload.hpp) with the result as a Check: FieldCheck::detail is `reason`.
Check read_payload_in_place(MessageType type, std::span<const std::uint8_t> payload,
                            MessageView& out, std::vector<Grasp>& grasps);

}  // namespace edgegrasp::protocol::detail
