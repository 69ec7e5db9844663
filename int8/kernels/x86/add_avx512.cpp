// AVX-512 residual ADD, 16 elements a vector: add_avx2.cpp's arithmetic (see there) on zmm, for
// the x86-avx512vnni Isa (whose CPUID check covers AVX-512 F/BW/VL). Compiled with those flags.
// GCC 12's avx512fintrin.h trips -Wuninitialized (GCC PR105593), as in conv2d_avx512vnni.cpp.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wuninitialized"
#if !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif
#include <immintrin.h>
#pragma GCC diagnostic pop

#include <cstring>

#include "add_isa.hpp"

namespace edgegrasp::int8::kernels::x86 {
namespace {

struct Round {
  __m512i half;     // 2^(e−1), or 0 for e = 0
  __m512i neg_fix;  // −1 where e > 0, or 0
  __m512i e;
};

Round make_round(std::int32_t shift) noexcept {
  const std::int32_t e = -shift;
  return {_mm512_set1_epi32(e > 0 ? std::int32_t{1} << (e - 1) : 0),
          _mm512_set1_epi32(e > 0 ? -1 : 0), _mm512_set1_epi32(e)};
}

// rdbpot as y + 2^(e−1) − [y < 0], then >> e (the proof in add_avx2.cpp).
__m512i round_shift(__m512i y, __m512i half, __m512i neg_fix, __m512i e) noexcept {
  const __m512i fix = _mm512_and_si512(_mm512_srai_epi32(y, 31), neg_fix);
  return _mm512_srav_epi32(_mm512_add_epi32(_mm512_add_epi32(y, half), fix), e);
}

// srdhm in its floor form; m may differ by lane, so the odd lanes' multiplier is shifted too.
__m512i srdhm(__m512i x, __m512i m) noexcept {
  const __m512i nudge = _mm512_set1_epi64(std::int64_t{1} << 30);
  const __m512i even = _mm512_srli_epi64(_mm512_add_epi64(_mm512_mul_epi32(x, m), nudge), 31);
  const __m512i odd = _mm512_slli_epi64(
      _mm512_add_epi64(_mm512_mul_epi32(_mm512_srli_epi64(x, 32), _mm512_srli_epi64(m, 32)), nudge),
      1);
  return _mm512_mask_blend_epi32(0xAAAA, even, odd);
}

// requantize((x − zp)·2^20, m, s) as floor(((x − zp)·m + 2^10) / 2^11), then the rounding shift;
// m is a broadcast. |term| ≤ 2^28.
__m512i input_term(__m512i x, __m512i zp, __m512i m, const Round& r) noexcept {
  const __m512i d = _mm512_sub_epi32(x, zp);
  const __m512i nudge = _mm512_set1_epi64(std::int64_t{1} << 10);
  const __m512i even = _mm512_srli_epi64(_mm512_add_epi64(_mm512_mul_epi32(d, m), nudge), 11);
  const __m512i odd =
      _mm512_slli_epi64(_mm512_add_epi64(_mm512_mul_epi32(_mm512_srli_epi64(d, 32), m), nudge), 21);
  return round_shift(_mm512_mask_blend_epi32(0xAAAA, even, odd), r.half, r.neg_fix, r.e);
}

struct Consts {
  __m512i zp1, zp2, m1, m2, mp, mn, zo, lo, hi;
  Round r1, r2, rp, rn;
};

template <bool kPairs>
__m512i add16(__m512i x1, __m512i x2, const Consts& c) noexcept {
  const __m512i sum =
      _mm512_add_epi32(input_term(x1, c.zp1, c.m1, c.r1), input_term(x2, c.zp2, c.m2, c.r2));
  __m512i v;
  if constexpr (kPairs) {
    const __mmask16 neg = _mm512_cmplt_epi32_mask(sum, _mm512_setzero_si512());
    const __m512i y = srdhm(sum, _mm512_mask_blend_epi32(neg, c.mp, c.mn));
    v = round_shift(y, _mm512_mask_blend_epi32(neg, c.rp.half, c.rn.half),
                    _mm512_mask_blend_epi32(neg, c.rp.neg_fix, c.rn.neg_fix),
                    _mm512_mask_blend_epi32(neg, c.rp.e, c.rn.e));
  } else {
    v = round_shift(srdhm(sum, c.mp), c.rp.half, c.rp.neg_fix, c.rp.e);
  }
  return _mm512_min_epi32(_mm512_max_epi32(_mm512_add_epi32(v, c.zo), c.lo), c.hi);
}

template <bool kPairs>
std::size_t add_loop(const Consts& c, const std::int8_t* x1, const std::int8_t* x2,
                     std::int8_t* out, std::size_t n) noexcept {
  const std::size_t steps = n / 16;
  for (std::size_t i = 0; i < steps * 16; i += 16) {
    __m128i a = _mm_setzero_si128(), b = _mm_setzero_si128();
    std::memcpy(&a, x1 + i, 16);
    std::memcpy(&b, x2 + i, 16);
    const __m512i r = add16<kPairs>(_mm512_cvtepi8_epi32(a), _mm512_cvtepi8_epi32(b), c);
    const __m128i bytes = _mm512_cvtepi32_epi8(r);  // values already clamped to int8
    std::memcpy(out + i, &bytes, 16);               // after both loads: out may alias
  }
  return steps * 16;
}

}  // namespace

std::size_t add_avx512(const AddParams& p, const std::int8_t* x1, const std::int8_t* x2,
                       std::int8_t* out, std::size_t n) noexcept {
  const Consts c{_mm512_set1_epi32(p.zp1),
                 _mm512_set1_epi32(p.zp2),
                 _mm512_set1_epi32(p.m1),
                 _mm512_set1_epi32(p.m2),
                 _mm512_set1_epi32(p.out.multiplier),
                 _mm512_set1_epi32(p.out.neg_multiplier),
                 _mm512_set1_epi32(p.out_zp),
                 _mm512_set1_epi32(p.act_min),
                 _mm512_set1_epi32(p.act_max),
                 make_round(p.s1),
                 make_round(p.s2),
                 make_round(p.out.shift),
                 make_round(p.out.neg_shift)};
  const bool pairs = p.out.multiplier != p.out.neg_multiplier || p.out.shift != p.out.neg_shift;
  return pairs ? add_loop<true>(c, x1, x2, out, n) : add_loop<false>(c, x1, x2, out, n);
}

}  // namespace edgegrasp::int8::kernels::x86
