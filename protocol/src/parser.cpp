#include "edgegrasp/protocol/parser.hpp"

#include <algorithm>

#include "edgegrasp/protocol/crc32c.hpp"
#include "header_read.hpp"
#include "payload_read.hpp"

namespace edgegrasp::protocol {

void Parser::set_max_payload(std::uint32_t max_payload) {
  limits_.max_payload = std::min(max_payload, kMaxPayloadCeiling);
}

ParseEvent Parser::fail(ErrorCode code, std::string detail) {
  state_ = State::kFailed;
  header_fill_ = 0;
  payload_.reset();
  payload_capacity_ = 0;
  payload_fill_ = 0;
  message_ = {};
  return {ParseEvent::Kind::kError, code, std::move(detail)};
}

inline ParseEvent Parser::finish(std::span<const std::uint8_t> payload, std::uint32_t payload_crc) {
  state_ = State::kHeader;
  header_fill_ = 0;
  if (payload_crc != header_.payload_crc) {
    return fail(ErrorCode::kBadPayloadCrc, "payload CRC-32C mismatch");
  }
  message_.seq = header_.seq;
  // The reason is a string literal: the success path builds no string.
  const detail::Check check = detail::read_payload_in_place(static_cast<MessageType>(header_.type),
                                                            payload, message_.message, grasps_);
  if (!check) return fail(check.code, check.reason);
  return {ParseEvent::Kind::kMessage, ErrorCode::kOk, {}};
}

ParseEvent Parser::next(std::span<const std::uint8_t>& in) {
  if (state_ == State::kFailed) return {ParseEvent::Kind::kError, ErrorCode::kInternal, "failed"};
  while (!in.empty()) {
    if (state_ == State::kHeader) {
      std::span<const std::uint8_t, kHeaderSize> header_in(header_bytes_);
      if (header_fill_ == 0 && in.size() >= kHeaderSize) {
        header_in = in.first<kHeaderSize>();  // whole in `in`: read in place
        in = in.subspan(kHeaderSize);
      } else {
        const std::size_t take = std::min(kHeaderSize - header_fill_, in.size());
        std::copy_n(in.begin(), take,
                    header_bytes_.begin() + static_cast<std::ptrdiff_t>(header_fill_));
        header_fill_ += take;
        in = in.subspan(take);
        if (header_fill_ < kHeaderSize) break;
      }
      const ErrorCode code = detail::read_header_inline(header_in, limits_.max_payload, header_);
      if (code != ErrorCode::kOk) return fail(code, std::string(to_string(code)));
      state_ = State::kPayload;
      // Whole payload already in `in` and nothing buffered: parse in place, no copy.
      if (in.size() >= header_.payload_length) {
        const auto payload = in.first(header_.payload_length);
        in = in.subspan(header_.payload_length);
        return finish(payload, crc32c(payload, 0));
      }
      // The previous message may view payload_; it is reused only from here on.
      if (payload_capacity_ < header_.payload_length) {
        // Bounded by the limit checked above; default-initialised, so no pass of zeroes.
        payload_.reset(new std::uint8_t[header_.payload_length]);
        payload_capacity_ = header_.payload_length;
      }
      payload_fill_ = 0;
      payload_crc_ = 0;
      continue;
    }
    // A payload spanning calls: the one copy, its CRC taken in the same pass.
    const std::size_t take = std::min(header_.payload_length - payload_fill_, in.size());
    payload_crc_ = crc32c_copy(in.first(take), payload_.get() + payload_fill_, payload_crc_);
    payload_fill_ += take;
    in = in.subspan(take);
    if (payload_fill_ == header_.payload_length) {
      return finish({payload_.get(), payload_fill_}, payload_crc_);
    }
  }
  return {ParseEvent::Kind::kNeedMore, ErrorCode::kOk, {}};
}

}  // namespace edgegrasp::protocol
