#include "edgegrasp/edge_fw/io/ppm_file.hpp"

#include <cctype>
#include <string>

namespace edgegrasp::edge_fw::io {
namespace {

// Reads one decimal header field, skipping whitespace and '#' comments.
bool field(std::span<const std::uint8_t> b, std::size_t& pos, std::uint32_t& value) {
  for (;;) {
    while (pos < b.size() && std::isspace(b[pos]) != 0) ++pos;
    if (pos < b.size() && b[pos] == '#') {
      while (pos < b.size() && b[pos] != '\n') ++pos;
      continue;
    }
    break;
  }
  std::uint32_t v = 0;
  std::size_t digits = 0;
  while (pos < b.size() && std::isdigit(b[pos]) != 0 && digits < 6) {
    v = v * 10 + static_cast<std::uint32_t>(b[pos] - '0');
    ++pos;
    ++digits;
  }
  value = v;
  return digits > 0 && (pos >= b.size() || std::isdigit(b[pos]) == 0);
}

Error header_error(ErrorCode code, std::string message) {
  return Error{code, "PPM header", std::move(message)};
}

}  // namespace

Result<RgbImage> parse_ppm(std::span<const std::uint8_t> bytes) {
  if (bytes.size() < 2 || bytes[0] != 'P' || bytes[1] != '6') {
    return header_error(ErrorCode::kBadMagic, "not a binary PPM (P6)");
  }
  std::size_t pos = 2;
  std::uint32_t w = 0, h = 0, maxval = 0;
  if (!field(bytes, pos, w) || !field(bytes, pos, h) || !field(bytes, pos, maxval)) {
    return header_error(ErrorCode::kMalformed, "malformed PPM header");
  }
  if (w < 1 || h < 1 || w > 8192 || h > 8192) {
    return header_error(ErrorCode::kFieldOutOfRange, "PPM size " + std::to_string(w) + "x" +
                                                         std::to_string(h) + " outside 1..8192");
  }
  if (maxval != 255) {
    return header_error(ErrorCode::kFieldOutOfRange,
                        "PPM maxval must be 255, not " + std::to_string(maxval));
  }
  if (pos >= bytes.size() || std::isspace(bytes[pos]) == 0) {
    return header_error(ErrorCode::kMalformed, "malformed PPM header");
  }
  ++pos;  // the single whitespace byte before the raster
  const std::size_t n = static_cast<std::size_t>(w) * h * 3;
  if (bytes.size() - pos < n) {
    return Error{ErrorCode::kTruncated, "PPM raster",
                 "PPM raster truncated: " + std::to_string(bytes.size() - pos) + " of " +
                     std::to_string(n) + " bytes"};
  }
  RgbImage img;
  img.height = static_cast<std::int32_t>(h);
  img.width = static_cast<std::int32_t>(w);
  img.pixels.assign(bytes.begin() + static_cast<std::ptrdiff_t>(pos),
                    bytes.begin() + static_cast<std::ptrdiff_t>(pos + n));
  return img;
}

}  // namespace edgegrasp::edge_fw::io
