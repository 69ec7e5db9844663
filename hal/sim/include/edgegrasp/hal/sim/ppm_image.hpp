#pragma once
// Netpbm images (binary P6 RGB and P5 grey, maxval 1..255): the raw format the file camera reads,
// chosen because it needs no codec library on the edge side.
#include <cstdint>
#include <span>
#include <string>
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

/// Parses the header; on failure returns false and says why in `error`. Never reads past `file`.
bool parse_ppm_header(std::span<const uint8_t> file, PpmHeader& header, std::string& error);

/// Decodes a whole P5/P6 file into packed RGB (grey is replicated, maxval rescaled to 255).
/// `rgb` must hold width*height*3 bytes. Returns false with `error` set on malformed input.
bool decode_ppm(std::span<const uint8_t> file, const PpmHeader& header, std::span<uint8_t> rgb,
                std::string& error);

/// Writes packed RGB as P6 (used by tests and tools to produce sequences).
std::vector<uint8_t> encode_ppm(uint32_t width, uint32_t height, std::span<const uint8_t> rgb);

}  // namespace edgegrasp::hal::sim
