#include "edgegrasp/protocol/encoder.hpp"

#include <stdexcept>
#include <string>

#include "edgegrasp/protocol/crc32c.hpp"
#include "edgegrasp/protocol/header.hpp"
#include "edgegrasp/protocol/limits.hpp"
#include "edgegrasp/protocol/payload.hpp"

namespace edgegrasp::protocol {
namespace {

// The checks of encode(); returns the payload size.
std::size_t checked_payload_size(const MessageView& m) {
  if (auto check = validate(m); !check) {
    throw std::invalid_argument("protocol::encode: " + check.detail);
  }
  const std::size_t payload_size_bytes = payload_size(m);
  if (payload_size_bytes > kMaxPayloadCeiling) {
    throw std::invalid_argument("protocol::encode: payload of " +
                                std::to_string(payload_size_bytes) +
                                " bytes exceeds the 16 MiB ceiling");
  }
  return payload_size_bytes;
}

void write_frame(const EnvelopeView& envelope, std::size_t payload_bytes,
                 std::span<std::uint8_t> out) {
  const auto payload = out.subspan(kHeaderSize, payload_bytes);
  write_payload(envelope.message, payload);
  Header h;
  h.type = static_cast<std::uint8_t>(type_of(envelope.message));
  h.seq = envelope.seq;
  h.payload_length = static_cast<std::uint32_t>(payload_bytes);
  h.payload_crc = crc32c(payload);
  write_header(h, out.first<kHeaderSize>());
}

}  // namespace

std::size_t encoded_size(const MessageView& m) {
  return kHeaderSize + payload_size(m);
}

void encode(const EnvelopeView& envelope, std::span<std::uint8_t> out) {
  const std::size_t payload_bytes = checked_payload_size(envelope.message);
  if (out.size() != kHeaderSize + payload_bytes) {
    throw std::invalid_argument("protocol::encode: buffer of " + std::to_string(out.size()) +
                                " bytes for a frame of " +
                                std::to_string(kHeaderSize + payload_bytes));
  }
  write_frame(envelope, payload_bytes, out);
}

std::size_t encode(const EnvelopeView& envelope, std::vector<std::uint8_t>& out) {
  const std::size_t payload_bytes = checked_payload_size(envelope.message);
  const std::size_t start = out.size();
  out.resize(start + kHeaderSize + payload_bytes);
  write_frame(envelope, payload_bytes, std::span<std::uint8_t>(out).subspan(start));
  return kHeaderSize + payload_bytes;
}

void encode(const Envelope& envelope, std::vector<std::uint8_t>& out) {
  (void)encode(view(envelope), out);
}

std::vector<std::uint8_t> encode(const Envelope& envelope) {
  std::vector<std::uint8_t> out;
  encode(envelope, out);
  return out;
}

}  // namespace edgegrasp::protocol
