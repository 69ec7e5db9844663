// aarch64 dot-product CONV2D microkernel: int8 × int8 → int32 with sdot, 16 MACs an instruction.
// The only TU compiled with -march=armv8.2-a+dotprod.
#include <arm_neon.h>

#include <cstddef>
#include <cstring>

#include "conv2d_isa.hpp"
#include "requantize_neon.hpp"

namespace edgegrasp::int8::kernels::neon {
namespace {

template <int MR>
void tile(const detail::UkernelArgs<std::int8_t>& a) noexcept {
  int32x4_t acc[static_cast<std::size_t>(MR)][4];
  for (int m = 0; m < MR; ++m) {
    for (int j = 0; j < 4; ++j) acc[m][j] = vld1q_s32(a.quant.bias + 4 * j);
  }
  // Weights: per group of 4 reduction elements, 16 channels × 4 int8 (4 channels per q-register).
  const auto* w = static_cast<const std::int8_t*>(static_cast<const void*>(a.weights));
  const std::int32_t groups = a.row_k / 4;
  for (std::int32_t ky = 0; ky < a.k_h; ++ky) {
    const std::int8_t* row = a.in + ky * a.row_step;
    for (std::int32_t g = 0; g < groups; ++g, w += 64) {
      const int8x16_t w0 = vld1q_s8(w);
      const int8x16_t w1 = vld1q_s8(w + 16);
      const int8x16_t w2 = vld1q_s8(w + 32);
      const int8x16_t w3 = vld1q_s8(w + 48);
      for (int m = 0; m < MR; ++m) {
        std::int32_t quad = 0;
        std::memcpy(&quad, row + m * a.pixel_step + 4 * g, sizeof(quad));
        const int8x16_t x = vreinterpretq_s8_s32(vdupq_n_s32(quad));
        acc[m][0] = vdotq_s32(acc[m][0], w0, x);
        acc[m][1] = vdotq_s32(acc[m][1], w1, x);
        acc[m][2] = vdotq_s32(acc[m][2], w2, x);
        acc[m][3] = vdotq_s32(acc[m][3], w3, x);
      }
    }
  }
  store_pixels<MR>(acc, a);
}

}  // namespace

void ukernel_dotprod(const detail::UkernelArgs<std::int8_t>& a, std::int32_t pixels,
                     std::int32_t blocks) noexcept {
  detail::dispatch_tile<kDotMr, kDotNb>(pixels, blocks,
                                        [&a]<int P, int /*blocks: 1*/>() { tile<P>(a); });
}

}  // namespace edgegrasp::int8::kernels::neon
