#include "edgegrasp/edge_fw/io/ppm_file.hpp"

#include <string>

#include "edgegrasp/hal/sim/ppm_image.hpp"

namespace edgegrasp::edge_fw::io {
namespace {

Error header_error(ErrorCode code, std::string message) {
  return Error{code, "PPM header", std::move(message)};
}

std::string size_text(const hal::sim::PpmHeader& h) {
  return std::to_string(h.width) + "x" + std::to_string(h.height);
}

}  // namespace

// The header is read by hal's one PPM parser (hal/sim/ppm_image.hpp); this adds the encoder's
// narrower rules (P6 only, maxval 255) and its codes.
Result<RgbImage> parse_ppm(std::span<const std::uint8_t> bytes) {
  hal::sim::PpmHeader h;
  using hal::sim::PpmStatus;
  switch (hal::sim::read_ppm_header(bytes, h)) {
    case PpmStatus::kOk:
      break;
    case PpmStatus::kBadMagic:
      return header_error(ErrorCode::kBadMagic, "not a binary PPM (P6)");
    case PpmStatus::kMalformed:
    case PpmStatus::kNoSeparator:
      if (h.channels != 3) return header_error(ErrorCode::kBadMagic, "not a binary PPM (P6)");
      return header_error(ErrorCode::kMalformed, "malformed PPM header");
    case PpmStatus::kSizeRange:
      if (h.channels != 3) return header_error(ErrorCode::kBadMagic, "not a binary PPM (P6)");
      return header_error(
          ErrorCode::kFieldOutOfRange,
          "PPM size " + size_text(h) + " outside 1.." + std::to_string(hal::sim::kPpmMaxDimension));
    case PpmStatus::kMaxvalRange:
      if (h.channels != 3) return header_error(ErrorCode::kBadMagic, "not a binary PPM (P6)");
      return header_error(ErrorCode::kFieldOutOfRange,
                          "PPM maxval must be 255, not " + std::to_string(h.maxval));
    case PpmStatus::kTruncated:
      break;  // below, once P6 and maxval are checked (the raster's size is this reader's)
  }
  if (h.channels != 3) return header_error(ErrorCode::kBadMagic, "not a binary PPM (P6)");
  if (h.maxval != 255) {
    return header_error(ErrorCode::kFieldOutOfRange,
                        "PPM maxval must be 255, not " + std::to_string(h.maxval));
  }
  const std::size_t n = std::size_t{h.width} * h.height * 3;
  const std::size_t have = bytes.size() - h.data_offset;
  if (have < n) {
    return Error{
        ErrorCode::kTruncated, "PPM raster",
        "PPM raster truncated: " + std::to_string(have) + " of " + std::to_string(n) + " bytes"};
  }
  RgbImage img;
  img.height = static_cast<std::int32_t>(h.height);
  img.width = static_cast<std::int32_t>(h.width);
  img.pixels.assign(bytes.begin() + static_cast<std::ptrdiff_t>(h.data_offset),
                    bytes.begin() + static_cast<std::ptrdiff_t>(h.data_offset + n));
  return img;
}

}  // namespace edgegrasp::edge_fw::io
