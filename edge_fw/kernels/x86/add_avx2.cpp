// AVX2 residual ADD, 8 elements a step. Same arithmetic as reference::add (section 1).
#include <immintrin.h>

#include <cstring>

#include "add_isa.hpp"

namespace edgegrasp::edge_fw::kernels::x86 {
namespace {

// requantize() per lane (srdhm as in conv2d_avx2.cpp); the odd lanes' multiplier sits in the high
// half of each 64-bit pair, so it is shifted down like x (the final step's pair varies by lane).
__m256i rq(__m256i x, __m256i m, __m256i e) noexcept {
  const __m256i nudge = _mm256_set1_epi64x(std::int64_t{1} << 30);
  const __m256i even = _mm256_srli_epi64(_mm256_add_epi64(_mm256_mul_epi32(x, m), nudge), 31);
  const __m256i odd = _mm256_slli_epi64(
      _mm256_add_epi64(_mm256_mul_epi32(_mm256_srli_epi64(x, 32), _mm256_srli_epi64(m, 32)), nudge),
      1);
  const __m256i y = _mm256_blend_epi32(even, odd, 0xAA);
  const __m256i one = _mm256_set1_epi32(1);
  const __m256i mask = _mm256_sub_epi32(_mm256_sllv_epi32(one, e), one);
  const __m256i rem = _mm256_and_si256(y, mask);
  const __m256i thr = _mm256_add_epi32(_mm256_srli_epi32(mask, 1), _mm256_srli_epi32(y, 31));
  return _mm256_sub_epi32(_mm256_srav_epi32(y, e), _mm256_cmpgt_epi32(rem, thr));
}

__m256i load8(const std::int8_t* p) noexcept {
  std::int64_t v = 0;
  std::memcpy(&v, p, sizeof v);
  return _mm256_cvtepi8_epi32(_mm_cvtsi64_si128(v));
}

}  // namespace

std::size_t add_avx2(const AddParams& p, const std::int8_t* x1, const std::int8_t* x2,
                     std::int8_t* out, std::size_t n) noexcept {
  const __m256i zp1 = _mm256_set1_epi32(p.zp1), zp2 = _mm256_set1_epi32(p.zp2);
  const __m256i m1 = _mm256_set1_epi32(p.m1), e1 = _mm256_set1_epi32(-p.s1);
  const __m256i m2 = _mm256_set1_epi32(p.m2), e2 = _mm256_set1_epi32(-p.s2);
  const __m256i mp = _mm256_set1_epi32(p.out.multiplier), ep = _mm256_set1_epi32(-p.out.shift);
  const __m256i mn = _mm256_set1_epi32(p.out.neg_multiplier),
                en = _mm256_set1_epi32(-p.out.neg_shift);
  const __m256i zo = _mm256_set1_epi32(p.out_zp);
  const __m256i lo = _mm256_set1_epi32(p.act_min), hi = _mm256_set1_epi32(p.act_max);
  const std::size_t steps = n / 8;
  for (std::size_t i = 0; i < steps * 8; i += 8) {
    // (x − zp)·2^20 ≤ 2^28 in magnitude; each term and their sum stay far inside int32.
    const __m256i a = rq(_mm256_slli_epi32(_mm256_sub_epi32(load8(x1 + i), zp1), 20), m1, e1);
    const __m256i b = rq(_mm256_slli_epi32(_mm256_sub_epi32(load8(x2 + i), zp2), 20), m2, e2);
    const __m256i sum = _mm256_add_epi32(a, b);
    const __m256i neg = _mm256_cmpgt_epi32(_mm256_setzero_si256(), sum);
    const __m256i v = rq(sum, _mm256_blendv_epi8(mp, mn, neg), _mm256_blendv_epi8(ep, en, neg));
    const __m256i r = _mm256_min_epi32(_mm256_max_epi32(_mm256_add_epi32(v, zo), lo), hi);
    // 8 int32 (already in int8 range) → 8 bytes: pick byte 0 of each lane, then join the halves.
    const __m256i shuf =
        _mm256_setr_epi8(0, 4, 8, 12, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, 0, 4, 8, 12,
                         -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1);
    const __m256i packed = _mm256_shuffle_epi8(r, shuf);
    const std::uint32_t lo4 = static_cast<std::uint32_t>(_mm256_extract_epi32(packed, 0));
    const std::uint32_t hi4 = static_cast<std::uint32_t>(_mm256_extract_epi32(packed, 4));
    std::memcpy(out + i, &lo4, 4);
    std::memcpy(out + i + 4, &hi4, 4);
  }
  return steps * 8;
}

}  // namespace edgegrasp::edge_fw::kernels::x86
