#include "edgegrasp/protocol/header.hpp"

#include <algorithm>
#include <cstring>

#include "edgegrasp/protocol/crc32c.hpp"
#include "edgegrasp/protocol/messages.hpp"
#include "header_read.hpp"

namespace edgegrasp::protocol {
namespace {

using detail::kHeaderCrcOffset;

template <typename T>
void store(std::span<std::uint8_t, kHeaderSize> out, std::size_t at, T v) {
  std::memcpy(out.data() + at, &v, sizeof(T));
}

}  // namespace

void write_header(const Header& h, std::span<std::uint8_t, kHeaderSize> out) {
  std::copy(kMagic.begin(), kMagic.end(), out.begin());
  out[4] = kFramingVersion;
  out[5] = h.type;
  store(out, 6, h.flags);
  store(out, 8, h.seq);
  store(out, 12, h.payload_length);
  store(out, 16, h.payload_crc);
  store(out, kHeaderCrcOffset, crc32c(std::span<const std::uint8_t>(out.data(), kHeaderCrcOffset)));
}

ErrorCode read_header(std::span<const std::uint8_t, kHeaderSize> in, std::uint32_t max_payload,
                      Header& out) {
  return detail::read_header_inline(in, max_payload, out);
}

}  // namespace edgegrasp::protocol
