#pragma once
// Netpbm images (binary P6 RGB and P5 grey, maxval 1..255): the raw format the file camera reads,
// chosen because it needs no codec library on the edge side. The repository's one PPM header
// parser: edge_fw/io's parse_ppm (the encode tool's P6 frames) reads its header through
// read_ppm_header. It lives here, in its own target edgegrasp::hal_ppm (standard library only),
// because hal may not depend on edge_fw while edge_fw may depend on hal.
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace edgegrasp::hal::sim {

struct PpmHeader {
  uint32_t width = 0;
  uint32_t height = 0;
  uint32_t channels = 0;  ///< 3 for P6, 1 for P5
  uint32_t maxval = 0;
  std::size_t data_offset = 0;  ///< first pixel byte
};

/// Largest image accepted: 8192 x 8192, so a corrupt header cannot ask for gigabytes.
inline constexpr uint32_t kPpmMaxDimension = 8192;

/// Why a header is refused (hal's convention: a small enum, each value documented).
enum class PpmStatus : uint8_t {
  kOk = 0,
  kBadMagic,     ///< not "P6" or "P5"
  kMalformed,    ///< a width, height or maxval field is missing or not a number
  kSizeRange,    ///< width or height 0 or above kPpmMaxDimension (header holds them)
  kMaxvalRange,  ///< maxval 0 or above 255 (header holds it)
  kNoSeparator,  ///< the header is not followed by the one whitespace byte
  kTruncated,    ///< fewer sample bytes than width * height * channels
};

/// One line for logs: "PPM size out of range (1..8192)", ...
std::string_view to_string(PpmStatus status) noexcept;

/// Parses the header into `header` (fields up to the refusal are filled). Never reads past `file`.
PpmStatus read_ppm_header(std::span<const uint8_t> file, PpmHeader& header);

/// read_ppm_header, with the reason as text in `error` on failure.
bool parse_ppm_header(std::span<const uint8_t> file, PpmHeader& header, std::string& error);

/// Decodes a whole P5/P6 file into packed RGB (grey is replicated, maxval rescaled to 255).
/// `rgb` must hold width*height*3 bytes. Returns false with `error` set on malformed input.
bool decode_ppm(std::span<const uint8_t> file, const PpmHeader& header, std::span<uint8_t> rgb,
                std::string& error);

/// Writes packed RGB as P6 (used by tests and tools to produce sequences).
std::vector<uint8_t> encode_ppm(uint32_t width, uint32_t height, std::span<const uint8_t> rgb);

}  // namespace edgegrasp::hal::sim
