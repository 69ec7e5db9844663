#include "edgegrasp/int8/model/preprocess.hpp"

#include <cstddef>

namespace edgegrasp::int8::model {

void preprocess_rgb(std::span<const std::uint8_t> rgb, std::int32_t height, std::int32_t width,
                    std::int32_t padded_h, std::int32_t padded_w,
                    std::span<std::int8_t> out) noexcept {
  preprocess_rgb_rows(rgb, height, width, padded_w, out, 0, padded_h);
}

void preprocess_rgb_rows(std::span<const std::uint8_t> rgb, std::int32_t height, std::int32_t width,
                         std::int32_t padded_w, std::span<std::int8_t> out, std::int32_t row_begin,
                         std::int32_t row_end) noexcept {
  const auto w = static_cast<std::size_t>(width);
  const auto pw = static_cast<std::size_t>(padded_w);
  for (std::int32_t y = row_begin; y < row_end; ++y) {
    const auto sy =
        static_cast<std::size_t>(y < height ? y : height - 1);  // replicate the last row
    const std::uint8_t* src = rgb.data() + sy * w * 3;
    std::int8_t* dst = out.data() + static_cast<std::size_t>(y) * pw * 3;
    for (std::size_t i = 0; i < w * 3; ++i) dst[i] = static_cast<std::int8_t>(src[i] - 128);
    for (std::size_t x = w; x < pw; ++x) {  // replicate the last column
      for (std::size_t c = 0; c < 3; ++c) dst[x * 3 + c] = dst[(w - 1) * 3 + c];
    }
  }
}

}  // namespace edgegrasp::int8::model
