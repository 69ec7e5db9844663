// Incremental frame parser: accepts the byte stream in any chunking (SPEC.md §4).
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "edgegrasp/protocol/error_code.hpp"
#include "edgegrasp/protocol/header.hpp"
#include "edgegrasp/protocol/limits.hpp"
#include "edgegrasp/protocol/message_view.hpp"

namespace edgegrasp::protocol {

struct ParseEvent {
  enum class Kind {
    kNeedMore,  // `in` is used up and no message is complete yet: feed more bytes
    kMessage,   // a message is complete: take it with Parser::message()
    kError,     // the stream is corrupt: close the connection (the parser stays failed)
  };
  Kind kind = Kind::kNeedMore;
  ErrorCode error = ErrorCode::kOk;  // for kError
  std::string detail;                // for kError: which check failed
};

class Parser {
 public:
  explicit Parser(Limits limits = {}) : limits_(limits) {}

  // Consumes bytes from the front of `in` (advancing it) until one message is complete, the
  // stream is found corrupt, or `in` is empty. Call again with the rest of `in` after kMessage.
  // The header is checked (magic, version, header CRC, type, flags, length <= limit) as soon as
  // its 24 bytes are in, before any payload byte is buffered; the payload's CRC and fields are
  // checked once it is complete.
  ParseEvent next(std::span<const std::uint8_t>& in);

  // The message completed by the last kMessage event, parsed in place: its strings, FRAME data
  // and grasps are views into the bytes of the last call's `in` (a frame that arrived whole in
  // it) or into the parser's own buffer (one that spanned calls). Valid until the next call to
  // next(), and only while those bytes are untouched; to_owned() copies what must live longer.
  [[nodiscard]] const EnvelopeView& message() const { return message_; }

  [[nodiscard]] bool failed() const { return state_ == State::kFailed; }
  // Bytes held of an incomplete frame (header or payload).
  [[nodiscard]] std::size_t buffered() const {
    return state_ == State::kPayload ? kHeaderSize + payload_fill_ : header_fill_;
  }
  // Tighten or relax the payload limit (e.g. to the value HELLO_ACK announced), up to 16 MiB.
  void set_max_payload(std::uint32_t max_payload);

 private:
  enum class State { kHeader, kPayload, kFailed };
  ParseEvent fail(ErrorCode code, std::string detail);
  ParseEvent finish(std::span<const std::uint8_t> payload, std::uint32_t payload_crc);

  Limits limits_;
  State state_ = State::kHeader;
  std::array<std::uint8_t, kHeaderSize> header_bytes_{};
  std::size_t header_fill_ = 0;
  Header header_{};
  // A payload that spans calls: gathered here (grown only to a checked payload_length, kept
  // across frames, never zero-filled), its CRC-32C taken in the same pass.
  std::unique_ptr<std::uint8_t[]> payload_;
  std::size_t payload_capacity_ = 0;
  std::size_t payload_fill_ = 0;
  std::uint32_t payload_crc_ = 0;
  std::vector<Grasp> grasps_;  // GRASPS decoded; message_ views them
  EnvelopeView message_;
};

}  // namespace edgegrasp::protocol
