// AVX2 residual ADD, 16 elements a step. Same arithmetic as reference::add (section 1), with the
// ADD's quantization being per tensor: every lane shares a multiplier and an exponent, so the
// rounding shift needs no per-lane mask and, unless the output has a LeakyReLU pair, no per-lane
// choice of pair.
#include <immintrin.h>

#include <cstring>

#include "add_isa.hpp"

namespace edgegrasp::int8::kernels::x86 {
namespace {

// rdbpot(y, e) as one add and one shift: y + 2^(e−1) − [y < 0], then >> e (e = 0: y itself).
// Equal to requantize.hpp's mask/threshold form: for y ≥ 0 the add carries into bit e iff the
// remainder is ≥ 2^(e−1), i.e. > threshold 2^(e−1) − 1; for y < 0 iff it is ≥ 2^(e−1) + 1, i.e.
// > threshold 2^(e−1). No overflow: |y| < 2^29 here (below), 2^(e−1) ≤ 2^30.
struct Round {
  __m256i half;     // 2^(e−1), or 0 for e = 0
  __m256i neg_fix;  // −1 where e > 0 (and'ed with y's sign), or 0
  __m256i e;        // per lane (srav), for the LeakyReLU pair's choice
};

Round make_round(std::int32_t shift) noexcept {
  const std::int32_t e = -shift;
  return {_mm256_set1_epi32(e > 0 ? std::int32_t{1} << (e - 1) : 0),
          _mm256_set1_epi32(e > 0 ? -1 : 0), _mm256_set1_epi32(e)};
}

__m256i round_shift(__m256i y, __m256i half, __m256i neg_fix, __m256i e) noexcept {
  const __m256i fix = _mm256_and_si256(_mm256_srai_epi32(y, 31), neg_fix);
  return _mm256_srav_epi32(_mm256_add_epi32(_mm256_add_epi32(y, half), fix), e);
}

// srdhm(x, m) in its floor form (requantize.hpp): even lanes from the low halves of the 64-bit
// products, odd lanes shifted into the high halves. m may differ by lane (the LeakyReLU pair's
// choice), so the odd lanes' multiplier is shifted down like x.
__m256i srdhm(__m256i x, __m256i m) noexcept {
  const __m256i nudge = _mm256_set1_epi64x(std::int64_t{1} << 30);
  const __m256i even = _mm256_srli_epi64(_mm256_add_epi64(_mm256_mul_epi32(x, m), nudge), 31);
  const __m256i odd = _mm256_slli_epi64(
      _mm256_add_epi64(_mm256_mul_epi32(_mm256_srli_epi64(x, 32), _mm256_srli_epi64(m, 32)), nudge),
      1);
  return _mm256_blend_epi32(even, odd, 0xAA);
}

// One input's term, requantize((x − zp)·2^20, m, s): srdhm((x − zp)·2^20, m) is
// floor(((x − zp)·m + 2^10) / 2^11), so the ·2^20 never needs doing. |term| ≤ 2^28. m is the
// same in every lane (a broadcast), so the odd lanes can use it unshifted.
__m256i input_term(__m256i x, __m256i zp, __m256i m, const Round& r) noexcept {
  const __m256i d = _mm256_sub_epi32(x, zp);
  const __m256i nudge = _mm256_set1_epi64x(std::int64_t{1} << 10);
  const __m256i even = _mm256_srli_epi64(_mm256_add_epi64(_mm256_mul_epi32(d, m), nudge), 11);
  // The odd lanes' floor((p + 2^10) / 2^11) belongs in bits 32–63: shift left by 32 − 11.
  const __m256i odd =
      _mm256_slli_epi64(_mm256_add_epi64(_mm256_mul_epi32(_mm256_srli_epi64(d, 32), m), nudge), 21);
  const __m256i y = _mm256_blend_epi32(even, odd, 0xAA);
  return round_shift(y, r.half, r.neg_fix, r.e);
}

struct Consts {
  __m256i zp1, zp2, m1, m2, mp, mn, zo, lo, hi;
  Round r1, r2, rp, rn;
};

// 8 lanes of x1, x2 (int32) → 8 int32 already clamped to int8. kPairs: the output's LeakyReLU
// pair differs from the positive one, so each lane picks by the sign of its sum.
template <bool kPairs>
__m256i add8(__m256i x1, __m256i x2, const Consts& c) noexcept {
  // Each term ≤ 2^28 in magnitude, so the sum stays inside ±2^29 (reference/add.cpp's budget).
  const __m256i sum =
      _mm256_add_epi32(input_term(x1, c.zp1, c.m1, c.r1), input_term(x2, c.zp2, c.m2, c.r2));
  __m256i v;
  if constexpr (kPairs) {
    const __m256i neg = _mm256_cmpgt_epi32(_mm256_setzero_si256(), sum);
    const __m256i y = srdhm(sum, _mm256_blendv_epi8(c.mp, c.mn, neg));
    v = round_shift(y, _mm256_blendv_epi8(c.rp.half, c.rn.half, neg),
                    _mm256_blendv_epi8(c.rp.neg_fix, c.rn.neg_fix, neg),
                    _mm256_blendv_epi8(c.rp.e, c.rn.e, neg));
  } else {
    v = round_shift(srdhm(sum, c.mp), c.rp.half, c.rp.neg_fix, c.rp.e);
  }
  return _mm256_min_epi32(_mm256_max_epi32(_mm256_add_epi32(v, c.zo), c.lo), c.hi);
}

template <bool kPairs>
std::size_t add_loop(const Consts& c, const std::int8_t* x1, const std::int8_t* x2,
                     std::int8_t* out, std::size_t n) noexcept {
  const std::size_t steps = n / 16;
  for (std::size_t i = 0; i < steps * 16; i += 16) {
    __m128i a = _mm_setzero_si128(), b = _mm_setzero_si128();
    std::memcpy(&a, x1 + i, 16);
    std::memcpy(&b, x2 + i, 16);
    const __m256i r0 = add8<kPairs>(_mm256_cvtepi8_epi32(a), _mm256_cvtepi8_epi32(b), c);
    const __m256i r1 = add8<kPairs>(_mm256_cvtepi8_epi32(_mm_srli_si128(a, 8)),
                                    _mm256_cvtepi8_epi32(_mm_srli_si128(b, 8)), c);
    // packs_epi32 interleaves 128-bit lanes: [r0 0–3, r1 0–3 | r0 4–7, r1 4–7]; 0xD8 restores
    // element order before the final pack (no saturation: values are already clamped).
    const __m256i w16 = _mm256_permute4x64_epi64(_mm256_packs_epi32(r0, r1), 0xD8);
    const __m128i bytes =
        _mm_packs_epi16(_mm256_castsi256_si128(w16), _mm256_extracti128_si256(w16, 1));
    std::memcpy(out + i, &bytes, 16);  // after both loads: out may alias x1 or x2
  }
  return steps * 16;
}

}  // namespace

std::size_t add_avx2(const AddParams& p, const std::int8_t* x1, const std::int8_t* x2,
                     std::int8_t* out, std::size_t n) noexcept {
  const Consts c{_mm256_set1_epi32(p.zp1),
                 _mm256_set1_epi32(p.zp2),
                 _mm256_set1_epi32(p.m1),
                 _mm256_set1_epi32(p.m2),
                 _mm256_set1_epi32(p.out.multiplier),
                 _mm256_set1_epi32(p.out.neg_multiplier),
                 _mm256_set1_epi32(p.out_zp),
                 _mm256_set1_epi32(p.act_min),
                 _mm256_set1_epi32(p.act_max),
                 make_round(p.s1),
                 make_round(p.s2),
                 make_round(p.out.shift),
                 make_round(p.out.neg_shift)};
  const bool pairs = p.out.multiplier != p.out.neg_multiplier || p.out.shift != p.out.neg_shift;
  return pairs ? add_loop<true>(c, x1, x2, out, n) : add_loop<false>(c, x1, x2, out, n);
}

}  // namespace edgegrasp::int8::kernels::x86
