// NEON residual ADD (armv7 and aarch64), 8 elements a step; the reference does the tail.
#include "edgegrasp/edge_fw/kernels/add.hpp"

#include <arm_neon.h>

#include "edgegrasp/edge_fw/kernels/reference/add.hpp"

namespace edgegrasp::edge_fw::kernels {
namespace {

// requantize() with one multiplier/exponent for all lanes (see requantize_neon.hpp).
int32x4_t rq(int32x4_t x, int32x4_t m, int32x4_t e) noexcept {
  const int32x4_t y = vqrdmulhq_s32(x, m);
  const int32x4_t one = vdupq_n_s32(1);
  const int32x4_t mask = vsubq_s32(vshlq_s32(one, e), one);
  const int32x4_t rem = vandq_s32(y, mask);
  const int32x4_t thr = vreinterpretq_s32_u32(vaddq_u32(vshrq_n_u32(vreinterpretq_u32_s32(mask), 1),
                                                        vshrq_n_u32(vreinterpretq_u32_s32(y), 31)));
  return vsubq_s32(vshlq_s32(y, vnegq_s32(e)), vreinterpretq_s32_u32(vcgtq_s32(rem, thr)));
}

}  // namespace

void add(const AddParams& p, Isa /*isa*/, std::span<const std::int8_t> x1,
         std::span<const std::int8_t> x2, std::span<std::int8_t> out) noexcept {
  const int32x4_t zp1 = vdupq_n_s32(p.zp1), zp2 = vdupq_n_s32(p.zp2);
  const int32x4_t m1 = vdupq_n_s32(p.m1), e1 = vdupq_n_s32(-p.s1);
  const int32x4_t m2 = vdupq_n_s32(p.m2), e2 = vdupq_n_s32(-p.s2);
  const int32x4_t mp = vdupq_n_s32(p.out.multiplier), ep = vdupq_n_s32(-p.out.shift);
  const int32x4_t mn = vdupq_n_s32(p.out.neg_multiplier), en = vdupq_n_s32(-p.out.neg_shift);
  const int32x4_t zo = vdupq_n_s32(p.out_zp);
  const int32x4_t lo = vdupq_n_s32(p.act_min), hi = vdupq_n_s32(p.act_max);
  const std::size_t n = out.size() / 8 * 8;
  const auto one_half = [&](int16x4_t a16, int16x4_t b16) {
    const int32x4_t a = rq(vshlq_n_s32(vsubq_s32(vmovl_s16(a16), zp1), 20), m1, e1);
    const int32x4_t b = rq(vshlq_n_s32(vsubq_s32(vmovl_s16(b16), zp2), 20), m2, e2);
    const int32x4_t sum = vaddq_s32(a, b);
    const uint32x4_t neg = vcltq_s32(sum, vdupq_n_s32(0));
    const int32x4_t v = rq(sum, vbslq_s32(neg, mn, mp), vbslq_s32(neg, en, ep));
    return vmovn_s32(vminq_s32(vmaxq_s32(vaddq_s32(v, zo), lo), hi));
  };
  for (std::size_t i = 0; i < n; i += 8) {
    const int16x8_t a = vmovl_s8(vld1_s8(x1.data() + i));
    const int16x8_t b = vmovl_s8(vld1_s8(x2.data() + i));
    const int16x4_t r0 = one_half(vget_low_s16(a), vget_low_s16(b));
    const int16x4_t r1 = one_half(vget_high_s16(a), vget_high_s16(b));
    vst1_s8(out.data() + i, vmovn_s16(vcombine_s16(r0, r1)));  // values already clamped
  }
  reference::add(p, x1.subspan(n), x2.subspan(n), out.subspan(n));
}

}  // namespace edgegrasp::edge_fw::kernels
