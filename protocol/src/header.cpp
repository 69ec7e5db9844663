#include "edgegrasp/protocol/header.hpp"

#include <algorithm>
#include <cstring>

#include "edgegrasp/protocol/crc32c.hpp"
#include "edgegrasp/protocol/messages.hpp"

namespace edgegrasp::protocol {
namespace {

constexpr std::size_t kHeaderCrcOffset = 20;

template <typename T>
void store(std::span<std::uint8_t, kHeaderSize> out, std::size_t at, T v) {
  std::memcpy(out.data() + at, &v, sizeof(T));
}
template <typename T>
T load(std::span<const std::uint8_t, kHeaderSize> in, std::size_t at) {
  T v{};
  std::memcpy(&v, in.data() + at, sizeof(T));
  return v;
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
  if (!std::equal(kMagic.begin(), kMagic.end(), in.begin())) return ErrorCode::kBadMagic;
  if (in[4] != kFramingVersion) return ErrorCode::kUnsupportedVersion;
  if (crc32c(in.first(kHeaderCrcOffset)) != load<std::uint32_t>(in, kHeaderCrcOffset)) {
    return ErrorCode::kBadHeaderCrc;
  }
  out.type = in[5];
  out.flags = load<std::uint16_t>(in, 6);
  out.seq = load<std::uint32_t>(in, 8);
  out.payload_length = load<std::uint32_t>(in, 12);
  out.payload_crc = load<std::uint32_t>(in, 16);
  if (out.type < static_cast<std::uint8_t>(MessageType::kHello) ||
      out.type > static_cast<std::uint8_t>(MessageType::kBye)) {
    return ErrorCode::kBadType;
  }
  if (out.flags != 0) return ErrorCode::kBadFlags;
  if (out.payload_length > max_payload) return ErrorCode::kTooLarge;
  return ErrorCode::kOk;
}

}  // namespace edgegrasp::protocol
