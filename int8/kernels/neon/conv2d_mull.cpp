// NEON CONV2D microkernel on int8 × int8 with vmull_s8 (armv7 and aarch64, no dot product needed):
// two products summed in int16 lanes, then vpadalq_s16 adds each lane pair into int32.
//
// Overflow budget (why the int16 step is exact for every model): a lane of
//   p = vmlal_s8(vmull_s8(x01, w01), x23, w23)
// holds x_k·w_{c,k} + x_{k+2}·w_{c,k+2}, two products only, whatever the layer's shape. The input
// is int8 (|x| ≤ 128; padding taps hold in_zp, also int8) and conv2d_is_valid refuses a weight of
// −128 (FORMAT.md section 1: weights in −127 … 127), so |p| ≤ 2·128·127 = 32 512 ≤ 32 767. A weight
// of −128 could reach 2·128·128 = 32 768 and wrap; such a conv never gets here (the encoder and the
// tests only pack convs conv2d_is_valid accepts). vpadalq_s16 widens before adding, and the int32
// sum is section 1's budget, as in the other kernels (wrapping adds, exact final value).
#include <arm_neon.h>

#include <cstddef>
#include <cstring>

#include "conv2d_isa.hpp"
#include "requantize_neon.hpp"

namespace edgegrasp::int8::kernels::neon {
namespace {

// The int8 pair (x_k, x_{k+1}) repeated 4 times: [x0 x1 x0 x1 x0 x1 x0 x1].
inline int8x8_t pair(const std::int8_t* p) noexcept {
  std::int16_t v = 0;
  std::memcpy(&v, p, sizeof(v));
  return vreinterpret_s8_s16(vdup_n_s16(v));
}

template <int MR>
void tile(const detail::UkernelArgs<std::int8_t>& a) noexcept {
  int32x4_t acc[static_cast<std::size_t>(MR)][4];
  for (int m = 0; m < MR; ++m) {
    for (int j = 0; j < 4; ++j) acc[m][j] = vld1q_s32(a.quant.bias + 4 * j);
  }
  // Weights: per group of 4 reduction elements k…k+3, per group of 4 channels, two int8x8:
  // [c0 k, c0 k+1, c1 k, c1 k+1, …, c3 k+1] then the same for k+2, k+3 (64 bytes a group).
  const auto* w = static_cast<const std::int8_t*>(static_cast<const void*>(a.weights));
  const std::int32_t groups = a.row_k / 4;
  for (std::int32_t ky = 0; ky < a.k_h; ++ky) {
    const std::int8_t* row = a.in + ky * a.row_step;
    for (std::int32_t g = 0; g < groups; ++g, w += 64) {
      for (int m = 0; m < MR; ++m) {
        const std::int8_t* x = row + m * a.pixel_step + 4 * g;
        const int8x8_t x01 = pair(x);
        const int8x8_t x23 = pair(x + 2);
        for (int j = 0; j < 4; ++j) {
          const int16x8_t p =
              vmlal_s8(vmull_s8(x01, vld1_s8(w + 16 * j)), x23, vld1_s8(w + 16 * j + 8));
          acc[m][j] = vpadalq_s16(acc[m][j], p);
        }
      }
    }
  }
  store_pixels<MR>(acc, a);
}

}  // namespace

void ukernel_mull(const detail::UkernelArgs<std::int8_t>& a, std::int32_t pixels,
                  std::int32_t blocks) noexcept {
  detail::dispatch_tile<kMullMr, kMullNb>(pixels, blocks,
                                          [&a]<int P, int /*blocks: 1*/>() { tile<P>(a); });
}

}  // namespace edgegrasp::int8::kernels::neon
