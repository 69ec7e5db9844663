#include "edgegrasp/int8/kernels/reference/depth_to_space.hpp"

#include <cstddef>

namespace edgegrasp::int8::kernels::reference {

void depth_to_space(const DepthToSpaceParams& p, std::span<const std::int8_t> in,
                    std::span<std::int8_t> out) noexcept {
  const auto at = [](std::int32_t i) { return static_cast<std::size_t>(i); };
  const std::int32_t block = p.block;
  const std::int32_t out_ch = p.out_ch;
  const std::int32_t in_ch = out_ch * block * block;
  const std::int32_t out_w = p.in_w * block;

  for (std::int32_t in_y = 0; in_y < p.in_h; ++in_y) {
    for (std::int32_t in_x = 0; in_x < p.in_w; ++in_x) {
      const std::int8_t* pixel = in.data() + (at(in_y) * at(p.in_w) + at(in_x)) * at(in_ch);
      for (std::int32_t dy = 0; dy < block; ++dy) {
        const std::int32_t out_y = in_y * block + dy;
        for (std::int32_t dx = 0; dx < block; ++dx) {
          const std::int32_t out_x = in_x * block + dx;
          std::int8_t* dst = out.data() + (at(out_y) * at(out_w) + at(out_x)) * at(out_ch);
          // Channel c of this output pixel is input channel (c·b + dy)·b + dx: a stride of b².
          const std::int8_t* src = pixel + at(dy * block + dx);
          for (std::int32_t c = 0; c < out_ch; ++c) dst[c] = src[at(c) * at(block * block)];
        }
      }
    }
  }
}

}  // namespace edgegrasp::int8::kernels::reference
