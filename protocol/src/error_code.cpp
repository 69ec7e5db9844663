#include "edgegrasp/protocol/error_code.hpp"

namespace edgegrasp::protocol {

std::string_view to_string(ErrorCode code) {
  switch (code) {
    case ErrorCode::kOk:
      return "ok";
    case ErrorCode::kBadMagic:
      return "bad_magic";
    case ErrorCode::kUnsupportedVersion:
      return "unsupported_version";
    case ErrorCode::kBadHeaderCrc:
      return "bad_header_crc";
    case ErrorCode::kBadPayloadCrc:
      return "bad_payload_crc";
    case ErrorCode::kTooLarge:
      return "too_large";
    case ErrorCode::kBadType:
      return "bad_type";
    case ErrorCode::kBadFlags:
      return "bad_flags";
    case ErrorCode::kBadField:
      return "bad_field";
    case ErrorCode::kUnexpectedMessage:
      return "unexpected_message";
    case ErrorCode::kUnknownModel:
      return "unknown_model";
    case ErrorCode::kUnauthorized:
      return "unauthorized";
    case ErrorCode::kUnsupportedScheme:
      return "unsupported_scheme";
    case ErrorCode::kOverloaded:
      return "overloaded";
    case ErrorCode::kTimeout:
      return "timeout";
    case ErrorCode::kShuttingDown:
      return "shutting_down";
    case ErrorCode::kInternal:
      return "internal";
  }
  return "unknown";
}

bool is_known(std::uint16_t code) {
  return code <= static_cast<std::uint16_t>(ErrorCode::kInternal);
}

}  // namespace edgegrasp::protocol
