// AVX-512 VNNI CONV2D microkernel. Compiled with -mavx512f -mavx512bw -mavx512vl -mavx512vnni;
// reached only when CPUID reports all four.
// GCC 12's own avx512fintrin.h trips -Wuninitialized on _mm512_undefined_* at -O2 (GCC PR105593);
// the diagnostic is located in the header, so silencing it around the include is enough.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wuninitialized"
#if !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif
#include <immintrin.h>
#pragma GCC diagnostic pop

#include <cstring>

#include "../tile_dispatch.hpp"
#include "conv2d_isa.hpp"

namespace edgegrasp::int8::kernels::x86 {
namespace {

// requantize() of section 1 on 16 lanes; same formulation as the AVX2 path.
__m512i requantize16(__m512i acc, const detail::QuantArrays& q, std::size_t off, __m512i zp,
                     __m512i lo, __m512i hi) noexcept {
  const __mmask16 neg = _mm512_cmplt_epi32_mask(acc, _mm512_setzero_si512());
  const __m512i m = _mm512_mask_blend_epi32(neg, _mm512_loadu_si512(q.mult + off),
                                            _mm512_loadu_si512(q.neg_mult + off));
  const __m512i e = _mm512_mask_blend_epi32(neg, _mm512_loadu_si512(q.exponent + off),
                                            _mm512_loadu_si512(q.neg_exponent + off));
  const __m512i nudge = _mm512_set1_epi64(std::int64_t{1} << 30);
  const __m512i even = _mm512_srli_epi64(_mm512_add_epi64(_mm512_mul_epi32(acc, m), nudge), 31);
  const __m512i odd = _mm512_slli_epi64(
      _mm512_add_epi64(_mm512_mul_epi32(_mm512_srli_epi64(acc, 32), _mm512_srli_epi64(m, 32)),
                       nudge),
      1);
  const __m512i x = _mm512_mask_blend_epi32(0xAAAA, even, odd);
  const __m512i one = _mm512_set1_epi32(1);
  const __m512i mask = _mm512_sub_epi32(_mm512_sllv_epi32(one, e), one);
  const __m512i rem = _mm512_and_si512(x, mask);
  const __m512i thr = _mm512_add_epi32(_mm512_srli_epi32(mask, 1), _mm512_srli_epi32(x, 31));
  __m512i v = _mm512_srav_epi32(x, e);
  v = _mm512_mask_add_epi32(v, _mm512_cmpgt_epi32_mask(rem, thr), v, one);
  v = _mm512_add_epi32(v, zp);
  return _mm512_min_epi32(_mm512_max_epi32(v, lo), hi);
}

template <int MR, int NB>
void tile(const detail::UkernelArgs<std::uint8_t>& a) noexcept {
  __m512i acc[static_cast<std::size_t>(MR)][static_cast<std::size_t>(NB)];
  for (int n = 0; n < NB; ++n) {
    const __m512i b = _mm512_loadu_si512(a.quant.bias + 16 * n);
    for (int m = 0; m < MR; ++m) acc[m][n] = b;
  }
  // Weights: per group of 4 reduction elements, 16 channels × 4 int8 = one zmm per block.
  const std::int32_t groups = a.row_k / 4;
  const std::byte* wbase = a.weights;
  for (std::int32_t ky = 0; ky < a.k_h; ++ky) {
    const std::uint8_t* row = a.in + ky * a.row_step;
    const std::byte* wrow =
        wbase + static_cast<std::size_t>(ky) * static_cast<std::size_t>(groups) * 64;
    for (std::int32_t g = 0; g < groups; ++g) {
      __m512i w[static_cast<std::size_t>(NB)];
      for (int n = 0; n < NB; ++n) {
        w[n] = _mm512_load_si512(wrow + static_cast<std::size_t>(n) * a.block_weight_bytes +
                                 static_cast<std::size_t>(g) * 64);
      }
      for (int m = 0; m < MR; ++m) {
        std::int32_t quad = 0;
        std::memcpy(&quad, row + m * a.pixel_step + 4 * g, sizeof(quad));
        const __m512i x = _mm512_set1_epi32(quad);
        for (int n = 0; n < NB; ++n) acc[m][n] = _mm512_dpbusd_epi32(acc[m][n], x, w[n]);
      }
    }
  }
  const __m512i zp = _mm512_set1_epi32(a.out_zp);
  const __m512i lo = _mm512_set1_epi32(a.act_min);
  const __m512i hi = _mm512_set1_epi32(a.act_max);
  detail::store_tile<MR, NB>(a, [&](int m, int n, std::int8_t* dst, std::int32_t valid) {
    const __mmask16 keep =
        valid >= 16 ? __mmask16{0xFFFF} : static_cast<__mmask16>((1u << valid) - 1u);
    const __m512i r =
        requantize16(acc[m][n], a.quant, static_cast<std::size_t>(16 * n), zp, lo, hi);
    _mm_mask_storeu_epi8(dst, keep, _mm512_cvtepi32_epi8(r));
  });
}

}  // namespace

void ukernel_avx512vnni(const detail::UkernelArgs<std::uint8_t>& a, std::int32_t pixels,
                        std::int32_t blocks) noexcept {
  detail::dispatch_tile<kVnniMr, kVnniNb>(pixels, blocks, [&a]<int P, int B>() { tile<P, B>(a); });
}

}  // namespace edgegrasp::int8::kernels::x86
