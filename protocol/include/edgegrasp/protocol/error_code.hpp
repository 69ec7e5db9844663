// Error codes on the wire (ERROR.code, HELLO_ACK.status, BYE.reason) and from the parser.
// Values are part of protocol v1 (SPEC.md §6): never renumber, only append.
#pragma once

#include <cstdint>
#include <string_view>

namespace edgegrasp::protocol {

enum class ErrorCode : std::uint16_t {
  kOk = 0,                  // no error (HELLO_ACK accepted, BYE normal close)
  kBadMagic = 1,            // header does not start with "EGRP"
  kUnsupportedVersion = 2,  // framing version or negotiated protocol range not supported
  kBadHeaderCrc = 3,        // header CRC-32C mismatch
  kBadPayloadCrc = 4,       // payload CRC-32C mismatch
  kTooLarge = 5,            // payload length above the receiver's limit
  kBadType = 6,             // unknown message type
  kBadFlags = 7,            // reserved flag bits set
  kBadField = 8,            // a payload field is out of range or the payload has the wrong size
  kUnexpectedMessage = 9,   // message not allowed in this session state or sequence out of order
  kUnknownModel = 10,       // HELLO names a model id the server does not hold
  kUnauthorized = 11,       // device not allowed, or device id does not match its certificate
  kUnsupportedScheme = 12,  // FRAME scheme the receiver does not handle
  kOverloaded = 13,         // too many connections or frames
  kTimeout = 14,            // handshake or idle timeout
  kShuttingDown = 15,       // server draining
  kInternal = 16,           // receiver failed while processing a valid message
};

// Stable lower-case name, e.g. "bad_payload_crc"; "unknown" for a value outside the enum.
std::string_view to_string(ErrorCode code);

// True for a value defined in protocol v1.
bool is_known(std::uint16_t code);

}  // namespace edgegrasp::protocol
