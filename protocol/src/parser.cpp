#include "edgegrasp/protocol/parser.hpp"

#include <algorithm>

#include "edgegrasp/protocol/crc32c.hpp"
#include "edgegrasp/protocol/payload.hpp"

namespace edgegrasp::protocol {

void Parser::set_max_payload(std::uint32_t max_payload) {
  limits_.max_payload = std::min(max_payload, kMaxPayloadCeiling);
}

ParseEvent Parser::fail(ErrorCode code, std::string detail) {
  state_ = State::kFailed;
  header_fill_ = 0;
  payload_.clear();
  payload_.shrink_to_fit();
  return {ParseEvent::Kind::kError, code, std::move(detail)};
}

ParseEvent Parser::finish(std::span<const std::uint8_t> payload) {
  state_ = State::kHeader;
  header_fill_ = 0;
  if (crc32c(payload) != header_.payload_crc) {
    return fail(ErrorCode::kBadPayloadCrc, "payload CRC-32C mismatch");
  }
  message_.seq = header_.seq;
  auto check = read_payload(static_cast<MessageType>(header_.type), payload, message_.message);
  payload_.clear();
  if (!check) return fail(check.code, std::move(check.detail));
  return {ParseEvent::Kind::kMessage, ErrorCode::kOk, {}};
}

ParseEvent Parser::next(std::span<const std::uint8_t>& in) {
  if (state_ == State::kFailed) return {ParseEvent::Kind::kError, ErrorCode::kInternal, "failed"};
  while (!in.empty()) {
    if (state_ == State::kHeader) {
      const std::size_t take = std::min(kHeaderSize - header_fill_, in.size());
      std::copy_n(in.begin(), take,
                  header_bytes_.begin() + static_cast<std::ptrdiff_t>(header_fill_));
      header_fill_ += take;
      in = in.subspan(take);
      if (header_fill_ < kHeaderSize) break;
      const ErrorCode code = read_header(header_bytes_, limits_.max_payload, header_);
      if (code != ErrorCode::kOk) return fail(code, std::string(to_string(code)));
      state_ = State::kPayload;
      if (header_.payload_length == 0) return finish({});
      // Whole payload already in `in` and nothing buffered: parse in place, no copy.
      if (in.size() >= header_.payload_length) {
        const auto payload = in.first(header_.payload_length);
        in = in.subspan(header_.payload_length);
        return finish(payload);
      }
      payload_.reserve(header_.payload_length);  // bounded by the limit checked above
      continue;
    }
    const std::size_t take = std::min(header_.payload_length - payload_.size(), in.size());
    payload_.insert(payload_.end(), in.begin(), in.begin() + static_cast<std::ptrdiff_t>(take));
    in = in.subspan(take);
    if (payload_.size() == header_.payload_length) return finish(payload_);
  }
  return {ParseEvent::Kind::kNeedMore, ErrorCode::kOk, {}};
}

}  // namespace edgegrasp::protocol
