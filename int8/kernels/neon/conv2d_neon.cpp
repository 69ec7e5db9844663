// Portable NEON CONV2D microkernel (armv7 and aarch64 without dot product): int16 input times
// int16 weights, vmlal_n_s16 into int32.
#include <arm_neon.h>

#include <cstddef>

#include "conv2d_isa.hpp"
#include "requantize_neon.hpp"

namespace edgegrasp::int8::kernels::neon {
namespace {

template <int MR>
void tile(const detail::UkernelArgs<std::int16_t>& a) noexcept {
  int32x4_t acc[static_cast<std::size_t>(MR)][4];
  for (int m = 0; m < MR; ++m) {
    for (int j = 0; j < 4; ++j) acc[m][j] = vld1q_s32(a.quant.bias + 4 * j);
  }
  // Weights: per reduction element, 16 channels of int16.
  const auto* w = static_cast<const std::int16_t*>(static_cast<const void*>(a.weights));
  for (std::int32_t ky = 0; ky < a.k_h; ++ky) {
    const std::int16_t* row = a.in + ky * a.row_step;
    for (std::int32_t k = 0; k < a.row_k; ++k, w += 16) {
      const int16x8_t w0 = vld1q_s16(w);
      const int16x8_t w1 = vld1q_s16(w + 8);
      for (int m = 0; m < MR; ++m) {
        const std::int16_t x = row[m * a.pixel_step + k];
        acc[m][0] = vmlal_n_s16(acc[m][0], vget_low_s16(w0), x);
        acc[m][1] = vmlal_n_s16(acc[m][1], vget_high_s16(w0), x);
        acc[m][2] = vmlal_n_s16(acc[m][2], vget_low_s16(w1), x);
        acc[m][3] = vmlal_n_s16(acc[m][3], vget_high_s16(w1), x);
      }
    }
  }
  store_pixels<MR>(acc, a);
}

}  // namespace

void ukernel_neon(const detail::UkernelArgs<std::int16_t>& a, std::int32_t pixels,
                  std::int32_t blocks) noexcept {
  detail::dispatch_tile<kNeonMr, kNeonNb>(pixels, blocks,
                                          [&a]<int P, int /*blocks: 1*/>() { tile<P>(a); });
}

}  // namespace edgegrasp::int8::kernels::neon
