#pragma once
// Reading a frame from disk for the encode tool and tests: binary PPM (P6, maxval 255) or raw
// interleaved RGB of a known size. Bounded: refuses headers that claim more than 8192×8192.

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

namespace edgegrasp::edge_fw::model {

struct RgbImage {
  std::int32_t height = 0, width = 0;
  std::vector<std::uint8_t> pixels;  // height·width·3
};

// Parses a P6 PPM held in memory; nullopt and *error on anything else.
std::optional<RgbImage> parse_ppm(std::span<const std::uint8_t> bytes, std::string* error);

}  // namespace edgegrasp::edge_fw::model
