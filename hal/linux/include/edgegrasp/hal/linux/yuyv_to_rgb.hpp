#pragma once
// YUYV 4:2:2 (V4L2_PIX_FMT_YUYV) to packed RGB, BT.601 limited range in 8.8 fixed point:
//   R = (298 C + 409 E + 128) >> 8, G = (298 C - 100 D - 208 E + 128) >> 8,
//   B = (298 C + 516 D + 128) >> 8, with C = Y - 16, D = U - 128, E = V - 128, clamped to 0..255.
// Worst-case magnitude 298*239 + 516*127 = 136760: fits int32 with room to spare.
#include <cstddef>
#include <cstdint>
#include <span>

namespace edgegrasp::hal::linuxhal {

/// Converts `height` rows of `width` pixels (width even) from `yuyv` rows of `stride` bytes
/// (>= 2 * width) into packed RGB (3 * width * height bytes). False if the sizes do not fit.
bool yuyv_to_rgb(std::span<const uint8_t> yuyv, uint32_t width, uint32_t height, std::size_t stride,
                 std::span<uint8_t> rgb);

}  // namespace edgegrasp::hal::linuxhal
