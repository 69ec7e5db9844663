#pragma once
// The detector graphs' image input, built one way wherever an image meets them (the server's RAW
// and JPEG frames, the edge's LOCAL scheme, the detect tools): 8-bit interleaved pixels (HWC) ->
// float planar R, G, B (CHW) in [0, 1], each value x · (1/255).
#include <cstddef>
#include <cstdint>
#include <span>

#include "edgegrasp/detect/tensor.hpp"

namespace edgegrasp::detect {

enum class ChannelOrder : std::uint8_t { kRgb, kBgr };  ///< the interleaved input's order

/// `pixels`: `height` rows of `width` 3-byte pixels, each row starting `row_stride` bytes after
/// the last (3 · width when packed). Writes 3 · height · width floats to `out` (R plane first).
void to_planar_unit(const std::uint8_t* pixels, std::size_t height, std::size_t width,
                    std::size_t row_stride, ChannelOrder order, float* out);

/// Packed RGB (height · width · 3 bytes) -> a {1, 3, height, width} tensor.
Tensor image_tensor(std::span<const std::uint8_t> rgb, std::int64_t height, std::int64_t width);

}  // namespace edgegrasp::detect
