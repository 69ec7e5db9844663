#include "edgegrasp/hal/sim/ppm_image.hpp"

#include <string_view>

namespace edgegrasp::hal::sim {
namespace {

bool is_space(uint8_t c) {
  return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\v' || c == '\f';
}

// Skips whitespace and '#' comments (which run to the end of the line).
void skip_separators(std::span<const uint8_t> file, std::size_t& pos) {
  while (pos < file.size()) {
    if (is_space(file[pos])) {
      ++pos;
    } else if (file[pos] == '#') {
      while (pos < file.size() && file[pos] != '\n') ++pos;
    } else {
      return;
    }
  }
}

bool read_number(std::span<const uint8_t> file, std::size_t& pos, uint32_t& value) {
  skip_separators(file, pos);
  const std::size_t start = pos;
  uint64_t v = 0;
  while (pos < file.size() && file[pos] >= '0' && file[pos] <= '9') {
    v = v * 10 + (file[pos] - '0');
    if (v > 0xFFFF'FFFFU) return false;
    ++pos;
  }
  value = static_cast<uint32_t>(v);
  return pos > start;
}

}  // namespace

std::string_view to_string(PpmStatus status) noexcept {
  switch (status) {
    case PpmStatus::kOk:
      return "ok";
    case PpmStatus::kBadMagic:
      return "not a binary PPM/PGM (expected magic P6 or P5)";
    case PpmStatus::kMalformed:
      return "truncated or malformed PPM header";
    case PpmStatus::kSizeRange:
      static_assert(kPpmMaxDimension == 8192, "the message below names the limit");
      return "PPM size out of range (1..8192)";
    case PpmStatus::kMaxvalRange:
      return "PPM maxval must be 1..255 (16-bit samples are not supported)";
    case PpmStatus::kNoSeparator:
      return "PPM header not followed by whitespace";
    case PpmStatus::kTruncated:
      return "PPM pixel data truncated";
  }
  return "unknown PPM status";
}

PpmStatus read_ppm_header(std::span<const uint8_t> file, PpmHeader& header) {
  header = PpmHeader{};
  if (file.size() < 2 || file[0] != 'P' || (file[1] != '6' && file[1] != '5')) {
    return PpmStatus::kBadMagic;
  }
  header.channels = file[1] == '6' ? 3 : 1;
  std::size_t pos = 2;
  if (!read_number(file, pos, header.width) || !read_number(file, pos, header.height) ||
      !read_number(file, pos, header.maxval)) {
    return PpmStatus::kMalformed;
  }
  if (header.width == 0 || header.height == 0 || header.width > kPpmMaxDimension ||
      header.height > kPpmMaxDimension) {
    return PpmStatus::kSizeRange;
  }
  if (header.maxval == 0 || header.maxval > 255) return PpmStatus::kMaxvalRange;
  // Exactly one whitespace byte separates the header from the samples.
  if (pos >= file.size() || !is_space(file[pos])) return PpmStatus::kNoSeparator;
  header.data_offset = pos + 1;
  const std::size_t need = std::size_t{header.width} * header.height * header.channels;
  if (file.size() - header.data_offset < need) return PpmStatus::kTruncated;
  return PpmStatus::kOk;
}

bool parse_ppm_header(std::span<const uint8_t> file, PpmHeader& header, std::string& error) {
  const PpmStatus status = read_ppm_header(file, header);
  if (status == PpmStatus::kOk) return true;
  error = to_string(status);
  return false;
}

bool decode_ppm(std::span<const uint8_t> file, const PpmHeader& header, std::span<uint8_t> rgb,
                std::string& error) {
  const std::size_t pixels = std::size_t{header.width} * header.height;
  if (rgb.size() < pixels * 3 || header.data_offset > file.size() ||
      file.size() - header.data_offset < pixels * header.channels) {
    error = "PPM buffer sizes do not match the header";
    return false;
  }
  const uint8_t* src = file.data() + header.data_offset;
  const uint32_t maxval = header.maxval;
  auto scale = [maxval](uint8_t v) -> uint8_t {
    if (maxval == 255) return v;
    const uint32_t clamped = v > maxval ? maxval : v;
    return static_cast<uint8_t>((clamped * 255U + maxval / 2) / maxval);
  };
  for (std::size_t i = 0; i < pixels; ++i) {
    if (header.channels == 3) {
      rgb[i * 3 + 0] = scale(src[i * 3 + 0]);
      rgb[i * 3 + 1] = scale(src[i * 3 + 1]);
      rgb[i * 3 + 2] = scale(src[i * 3 + 2]);
    } else {
      const uint8_t g = scale(src[i]);
      rgb[i * 3 + 0] = g;
      rgb[i * 3 + 1] = g;
      rgb[i * 3 + 2] = g;
    }
  }
  return true;
}

std::vector<uint8_t> encode_ppm(uint32_t width, uint32_t height, std::span<const uint8_t> rgb) {
  const std::string head =
      "P6\n" + std::to_string(width) + " " + std::to_string(height) + "\n255\n";
  std::vector<uint8_t> out(head.begin(), head.end());
  const std::size_t bytes = std::size_t{width} * height * 3;
  out.insert(out.end(), rgb.begin(),
             rgb.begin() + static_cast<std::ptrdiff_t>(std::min(bytes, rgb.size())));
  return out;
}

}  // namespace edgegrasp::hal::sim
