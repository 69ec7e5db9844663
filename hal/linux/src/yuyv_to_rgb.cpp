#include "edgegrasp/hal/linux/yuyv_to_rgb.hpp"

namespace edgegrasp::hal::linuxhal {
namespace {

inline uint8_t clamp_u8(int32_t v) {
  return static_cast<uint8_t>(v < 0 ? 0 : (v > 255 ? 255 : v));
}

inline void put_pixel(uint8_t* out, int32_t y, int32_t d, int32_t e) {
  const int32_t c = 298 * (y - 16) + 128;
  out[0] = clamp_u8((c + 409 * e) >> 8);
  out[1] = clamp_u8((c - 100 * d - 208 * e) >> 8);
  out[2] = clamp_u8((c + 516 * d) >> 8);
}

}  // namespace

bool yuyv_to_rgb(std::span<const uint8_t> yuyv, uint32_t width, uint32_t height, std::size_t stride,
                 std::span<uint8_t> rgb) {
  if (width % 2 != 0 || stride < std::size_t{width} * 2) return false;
  if (height > 0 && yuyv.size() < stride * (height - 1) + std::size_t{width} * 2) return false;
  if (rgb.size() < std::size_t{width} * height * 3) return false;
  for (uint32_t row = 0; row < height; ++row) {
    const uint8_t* in = yuyv.data() + stride * row;
    uint8_t* out = rgb.data() + std::size_t{width} * 3 * row;
    for (uint32_t pair = 0; pair < width / 2; ++pair, in += 4, out += 6) {
      const int32_t d = in[1] - 128;
      const int32_t e = in[3] - 128;
      put_pixel(out, in[0], d, e);
      put_pixel(out + 3, in[2], d, e);
    }
  }
  return true;
}

}  // namespace edgegrasp::hal::linuxhal
