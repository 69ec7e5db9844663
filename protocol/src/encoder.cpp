#include "edgegrasp/protocol/encoder.hpp"

#include <stdexcept>
#include <string>

#include "edgegrasp/protocol/crc32c.hpp"
#include "edgegrasp/protocol/header.hpp"
#include "edgegrasp/protocol/limits.hpp"
#include "edgegrasp/protocol/payload.hpp"

namespace edgegrasp::protocol {

void encode(const Envelope& envelope, std::vector<std::uint8_t>& out) {
  if (auto check = validate(envelope.message); !check) {
    throw std::invalid_argument("protocol::encode: " + check.detail);
  }
  const std::size_t start = out.size();
  out.resize(start + kHeaderSize);
  write_payload(envelope.message, out);
  const std::size_t payload_size = out.size() - start - kHeaderSize;
  if (payload_size > kMaxPayloadCeiling) {
    out.resize(start);
    throw std::invalid_argument("protocol::encode: payload of " + std::to_string(payload_size) +
                                " bytes exceeds the 16 MiB ceiling");
  }
  Header h;
  h.type = static_cast<std::uint8_t>(type_of(envelope.message));
  h.seq = envelope.seq;
  h.payload_length = static_cast<std::uint32_t>(payload_size);
  h.payload_crc =
      crc32c(std::span<const std::uint8_t>(out.data() + start + kHeaderSize, payload_size));
  write_header(h, std::span<std::uint8_t, kHeaderSize>(out.data() + start, kHeaderSize));
}

std::vector<std::uint8_t> encode(const Envelope& envelope) {
  std::vector<std::uint8_t> out;
  encode(envelope, out);
  return out;
}

}  // namespace edgegrasp::protocol
