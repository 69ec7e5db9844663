// NEON residual ADD (armv7 and aarch64), 8 elements a step; the reference does the tail. The ADD's
// quantization is per tensor, so every lane shares a multiplier and an exponent: the rounding
// shift is vrshlq with a sign fix-up, and the output's pair is chosen per lane only for LeakyReLU.
#include "edgegrasp/int8/kernels/add.hpp"

#include <arm_neon.h>

#include "edgegrasp/int8/kernels/reference/add.hpp"

namespace edgegrasp::int8::kernels {
namespace {

// rdbpot(y, e) with neg_e = −e in every lane of a lane group: vrshlq by −e rounds half up, i.e.
// (y + 2^(e−1)) >> e without overflow; subtracting 1 from a negative y first (and'ing y with
// −e keeps y's sign bit only when e > 0) makes ties go away from zero as rdbpot does: y < 0
// then carries iff the remainder is ≥ 2^(e−1) + 1, > rdbpot's threshold 2^(e−1). No saturation:
// |y| < 2^29 here.
int32x4_t round_shift(int32x4_t y, int32x4_t neg_e) noexcept {
  const int32x4_t fix = vshrq_n_s32(vandq_s32(y, neg_e), 31);
  return vrshlq_s32(vqaddq_s32(y, fix), neg_e);
}

// requantize() with one multiplier/exponent (see requantize_neon.hpp for vqrdmulhq_s32).
int32x4_t rq(int32x4_t x, int32x4_t m, int32x4_t neg_e) noexcept {
  return round_shift(vqrdmulhq_s32(x, m), neg_e);
}

struct Consts {
  int32x4_t zp1, zp2, m1, e1, m2, e2, mp, ep, mn, en, zo, lo, hi;
};

// 4 lanes → 4 int16 already clamped to int8. kPairs: the LeakyReLU pair differs from the
// positive one, so each lane picks by the sign of its sum.
template <bool kPairs>
int16x4_t add4(int16x4_t a16, int16x4_t b16, const Consts& c) noexcept {
  // (x − zp)·2^20 ≤ 2^28 in magnitude; each term and their sum stay far inside int32.
  const int32x4_t a = rq(vshlq_n_s32(vsubq_s32(vmovl_s16(a16), c.zp1), 20), c.m1, c.e1);
  const int32x4_t b = rq(vshlq_n_s32(vsubq_s32(vmovl_s16(b16), c.zp2), 20), c.m2, c.e2);
  const int32x4_t sum = vaddq_s32(a, b);
  int32x4_t v;
  if constexpr (kPairs) {
    const uint32x4_t neg = vcltq_s32(sum, vdupq_n_s32(0));
    v = rq(sum, vbslq_s32(neg, c.mn, c.mp), vbslq_s32(neg, c.en, c.ep));
  } else {
    v = rq(sum, c.mp, c.ep);
  }
  return vmovn_s32(vminq_s32(vmaxq_s32(vaddq_s32(v, c.zo), c.lo), c.hi));
}

template <bool kPairs>
std::size_t add_loop(const Consts& c, const std::int8_t* x1, const std::int8_t* x2,
                     std::int8_t* out, std::size_t n) noexcept {
  const std::size_t steps = n / 8;
  for (std::size_t i = 0; i < steps * 8; i += 8) {
    const int16x8_t a = vmovl_s8(vld1_s8(x1 + i));
    const int16x8_t b = vmovl_s8(vld1_s8(x2 + i));
    const int16x4_t r0 = add4<kPairs>(vget_low_s16(a), vget_low_s16(b), c);
    const int16x4_t r1 = add4<kPairs>(vget_high_s16(a), vget_high_s16(b), c);
    vst1_s8(out + i, vmovn_s16(vcombine_s16(r0, r1)));  // after both loads: out may alias
  }
  return steps * 8;
}

}  // namespace

void add(const AddParams& p, Isa /*isa*/, std::span<const std::int8_t> x1,
         std::span<const std::int8_t> x2, std::span<std::int8_t> out) noexcept {
  const Consts c{vdupq_n_s32(p.zp1),
                 vdupq_n_s32(p.zp2),
                 vdupq_n_s32(p.m1),
                 vdupq_n_s32(p.s1),  // −e: the shift itself
                 vdupq_n_s32(p.m2),
                 vdupq_n_s32(p.s2),
                 vdupq_n_s32(p.out.multiplier),
                 vdupq_n_s32(p.out.shift),
                 vdupq_n_s32(p.out.neg_multiplier),
                 vdupq_n_s32(p.out.neg_shift),
                 vdupq_n_s32(p.out_zp),
                 vdupq_n_s32(p.act_min),
                 vdupq_n_s32(p.act_max)};
  const bool pairs = p.out.multiplier != p.out.neg_multiplier || p.out.shift != p.out.neg_shift;
  const std::size_t done = pairs ? add_loop<true>(c, x1.data(), x2.data(), out.data(), out.size())
                                 : add_loop<false>(c, x1.data(), x2.data(), out.data(), out.size());
  reference::add(p, x1.subspan(done), x2.subspan(done), out.subspan(done));
}

}  // namespace edgegrasp::int8::kernels
