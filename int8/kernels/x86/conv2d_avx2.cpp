// AVX2 CONV2D microkernel. Compiled with -mavx2; reached only when CPUID reports AVX2.
#include <immintrin.h>

#include <cstring>

#include "../tile_dispatch.hpp"
#include "conv2d_isa.hpp"

namespace edgegrasp::int8::kernels::x86 {
namespace {

// requantize() of section 1 on 8 lanes, choosing the pair by the sign of acc; then zp and clamp.
// srdhm as (acc·m + 2^30) >> 31 in 64 bits (equal for valid m, see requantize.hpp).
__m256i requantize8(__m256i acc, const detail::QuantArrays& q, std::size_t off, __m256i zp,
                    __m256i lo, __m256i hi) noexcept {
  const __m256i neg = _mm256_cmpgt_epi32(_mm256_setzero_si256(), acc);
  const auto ld = [off](const std::int32_t* p) {
    return _mm256_loadu_si256(static_cast<const __m256i*>(static_cast<const void*>(p + off)));
  };
  const __m256i m = _mm256_blendv_epi8(ld(q.mult), ld(q.neg_mult), neg);
  const __m256i e = _mm256_blendv_epi8(ld(q.exponent), ld(q.neg_exponent), neg);
  const __m256i nudge = _mm256_set1_epi64x(std::int64_t{1} << 30);
  const __m256i even = _mm256_srli_epi64(_mm256_add_epi64(_mm256_mul_epi32(acc, m), nudge), 31);
  const __m256i odd = _mm256_slli_epi64(
      _mm256_add_epi64(_mm256_mul_epi32(_mm256_srli_epi64(acc, 32), _mm256_srli_epi64(m, 32)),
                       nudge),
      1);
  const __m256i x = _mm256_blend_epi32(even, odd, 0xAA);
  const __m256i one = _mm256_set1_epi32(1);
  const __m256i mask = _mm256_sub_epi32(_mm256_sllv_epi32(one, e), one);
  const __m256i rem = _mm256_and_si256(x, mask);
  const __m256i thr = _mm256_add_epi32(_mm256_srli_epi32(mask, 1), _mm256_srli_epi32(x, 31));
  __m256i v = _mm256_srav_epi32(x, e);
  v = _mm256_sub_epi32(v, _mm256_cmpgt_epi32(rem, thr));  // cmpgt is −1 where true
  v = _mm256_add_epi32(v, zp);
  return _mm256_min_epi32(_mm256_max_epi32(v, lo), hi);
}

template <int MR>
void tile(const detail::UkernelArgs<std::int16_t>& a) noexcept {
  __m256i acc[static_cast<std::size_t>(MR)][2];
  const auto* bias = static_cast<const void*>(a.quant.bias);
  const __m256i b0 = _mm256_loadu_si256(static_cast<const __m256i*>(bias));
  const __m256i b1 = _mm256_loadu_si256(static_cast<const __m256i*>(bias) + 1);
  for (int m = 0; m < MR; ++m) {
    acc[m][0] = b0;
    acc[m][1] = b1;
  }
  // Weights: per pair of reduction elements, 16 channels × 2 int16 = two ymm (channels 0–7, 8–15).
  const auto* w = static_cast<const __m256i*>(static_cast<const void*>(a.weights));
  const std::int32_t pairs = a.row_k / 2;
  for (std::int32_t ky = 0; ky < a.k_h; ++ky) {
    const std::int16_t* row = a.in + ky * a.row_step;
    for (std::int32_t g = 0; g < pairs; ++g, w += 2) {
      const __m256i w0 = _mm256_load_si256(w);
      const __m256i w1 = _mm256_load_si256(w + 1);
      for (int m = 0; m < MR; ++m) {
        std::int32_t pair = 0;
        std::memcpy(&pair, row + m * a.pixel_step + 2 * g, sizeof(pair));
        const __m256i x = _mm256_set1_epi32(pair);
        acc[m][0] = _mm256_add_epi32(acc[m][0], _mm256_madd_epi16(x, w0));
        acc[m][1] = _mm256_add_epi32(acc[m][1], _mm256_madd_epi16(x, w1));
      }
    }
  }
  const __m256i zp = _mm256_set1_epi32(a.out_zp);
  const __m256i lo = _mm256_set1_epi32(a.act_min);
  const __m256i hi = _mm256_set1_epi32(a.act_max);
  detail::store_tile<MR, 1>(a, [&](int m, int /*n: 0*/, std::int8_t* dst, std::int32_t valid) {
    const __m256i r0 = requantize8(acc[m][0], a.quant, 0, zp, lo, hi);
    const __m256i r1 = requantize8(acc[m][1], a.quant, 8, zp, lo, hi);
    // packs_epi32 interleaves 128-bit lanes: [r0 0–3, r1 0–3 | r0 4–7, r1 4–7]; 0xD8 restores
    // channel order before the final pack to bytes (no saturation: values are already clamped).
    const __m256i w16 = _mm256_permute4x64_epi64(_mm256_packs_epi32(r0, r1), 0xD8);
    const __m128i bytes =
        _mm_packs_epi16(_mm256_castsi256_si128(w16), _mm256_extracti128_si256(w16, 1));
    if (valid >= 16) {
      _mm_storeu_si128(static_cast<__m128i*>(static_cast<void*>(dst)), bytes);
    } else {
      alignas(16) std::int8_t tmp[16];
      _mm_store_si128(static_cast<__m128i*>(static_cast<void*>(tmp)), bytes);
      std::memcpy(dst, tmp, static_cast<std::size_t>(valid));
    }
  });
}

}  // namespace

void ukernel_avx2(const detail::UkernelArgs<std::int16_t>& a, std::int32_t pixels,
                  std::int32_t blocks) noexcept {
  detail::dispatch_tile<kAvx2Mr, kAvx2Nb>(pixels, blocks,
                                          [&a]<int P, int /*blocks: 1*/>() { tile<P>(a); });
}

}  // namespace edgegrasp::int8::kernels::x86
