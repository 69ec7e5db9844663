#pragma once
// Interleaved 8-bit images owned by the caller (RGB for colour, one channel for masks).
#include <cstdint>
#include <vector>

namespace edgegrasp::sim {

struct RgbImage {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> rgb;  // row-major, 3 bytes per pixel, R G B
};

struct LabelImage {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> labels;  // row-major; 0 = table, k = object id k (1-based)
};

}  // namespace edgegrasp::sim
