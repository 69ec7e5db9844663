#include "edgegrasp/detect/image_tensor.hpp"

#include <cassert>

namespace edgegrasp::detect {

void to_planar_unit(const std::uint8_t* pixels, std::size_t height, std::size_t width,
                    std::size_t row_stride, ChannelOrder order, float* out) {
  const std::size_t plane = height * width;
  const std::size_t r = order == ChannelOrder::kRgb ? 0 : 2;
  const std::size_t b = 2 - r;
  for (std::size_t y = 0; y < height; ++y) {
    const std::uint8_t* row = pixels + y * row_stride;
    for (std::size_t x = 0; x < width; ++x) {
      const std::size_t i = y * width + x;
      out[i] = static_cast<float>(row[3 * x + r]) * (1.0F / 255.0F);
      out[plane + i] = static_cast<float>(row[3 * x + 1]) * (1.0F / 255.0F);
      out[2 * plane + i] = static_cast<float>(row[3 * x + b]) * (1.0F / 255.0F);
    }
  }
}

Tensor image_tensor(std::span<const std::uint8_t> rgb, std::int64_t height, std::int64_t width) {
  Tensor t({1, 3, height, width});
  const auto h = static_cast<std::size_t>(height);
  const auto w = static_cast<std::size_t>(width);
  assert(rgb.size() == h * w * 3);
  to_planar_unit(rgb.data(), h, w, 3 * w, ChannelOrder::kRgb, t.data.data());
  return t;
}

}  // namespace edgegrasp::detect
