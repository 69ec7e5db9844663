#pragma once
// Reading a frame from disk for the encode tool and tests: binary PPM (P6, maxval 255). Bounded:
// refuses headers that claim more than 8192×8192. Not part of the encoder core (the robot's
// frames come from hal::Camera).

#include <cstdint>
#include <span>
#include <vector>

#include "edgegrasp/edge_fw/result.hpp"

namespace edgegrasp::edge_fw::io {

struct RgbImage {
  std::int32_t height = 0, width = 0;
  std::vector<std::uint8_t> pixels;  // height·width·3
};

// Parses a P6 PPM held in memory. Refuses: kBadMagic (not "P6"), kMalformed (the header does not
// parse), kFieldOutOfRange (size, maxval), kTruncated (the raster); where is "PPM header" or
// "PPM raster".
Result<RgbImage> parse_ppm(std::span<const std::uint8_t> bytes);

}  // namespace edgegrasp::edge_fw::io
