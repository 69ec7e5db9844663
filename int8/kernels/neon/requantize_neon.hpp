#pragma once
// requantize() of models/FORMAT.md section 1 on int32x4 and the epilogue of the NEON microkernels.
// Everything here has internal linkage on purpose: each microkernel TU gets its own copy compiled
// for its own -march, so the linker can never hand the dotprod TU's copy to a Cortex-A53.

#include <arm_neon.h>

#include <cstdint>
#include <cstring>

#include "../tile_dispatch.hpp"
#include "../ukernel_args.hpp"

namespace edgegrasp::int8::kernels::neon {
namespace {

// vqrdmulhq_s32 is (2·a·b + 2^31) >> 32 = (a·b + 2^30) >> 31, saturating only at a = b = INT32_MIN:
// exactly srdhm() for a valid multiplier (requantize.hpp). The rounding shift mirrors rdbpot().
inline int32x4_t requantize4(int32x4_t acc, const detail::QuantArrays& q, std::size_t off,
                             int32x4_t zp, int32x4_t lo, int32x4_t hi) noexcept {
  const uint32x4_t neg = vcltq_s32(acc, vdupq_n_s32(0));
  const int32x4_t m = vbslq_s32(neg, vld1q_s32(q.neg_mult + off), vld1q_s32(q.mult + off));
  const int32x4_t e = vbslq_s32(neg, vld1q_s32(q.neg_exponent + off), vld1q_s32(q.exponent + off));
  const int32x4_t x = vqrdmulhq_s32(acc, m);
  const int32x4_t one = vdupq_n_s32(1);
  const int32x4_t mask = vsubq_s32(vshlq_s32(one, e), one);
  const int32x4_t rem = vandq_s32(x, mask);
  const int32x4_t thr = vreinterpretq_s32_u32(vaddq_u32(vshrq_n_u32(vreinterpretq_u32_s32(mask), 1),
                                                        vshrq_n_u32(vreinterpretq_u32_s32(x), 31)));
  int32x4_t v = vshlq_s32(x, vnegq_s32(e));  // a negative count shifts right, arithmetic
  v = vsubq_s32(v, vreinterpretq_s32_u32(vcgtq_s32(rem, thr)));
  v = vaddq_s32(v, zp);
  return vminq_s32(vmaxq_s32(v, lo), hi);
}

// Requantizes 16 channels of one pixel and stores the first `valid` (≤ 16) bytes.
inline void store16(const int32x4_t acc[4], const detail::QuantArrays& q, int32x4_t zp,
                    int32x4_t lo, int32x4_t hi, std::int8_t* dst, std::int32_t valid) noexcept {
  const int32x4_t r0 = requantize4(acc[0], q, 0, zp, lo, hi);
  const int32x4_t r1 = requantize4(acc[1], q, 4, zp, lo, hi);
  const int32x4_t r2 = requantize4(acc[2], q, 8, zp, lo, hi);
  const int32x4_t r3 = requantize4(acc[3], q, 12, zp, lo, hi);
  const int16x8_t h0 = vcombine_s16(vmovn_s32(r0), vmovn_s32(r1));
  const int16x8_t h1 = vcombine_s16(vmovn_s32(r2), vmovn_s32(r3));
  const int8x16_t b = vcombine_s8(vmovn_s16(h0), vmovn_s16(h1));  // values already clamped
  if (valid >= 16) {
    vst1q_s8(dst, b);
    return;
  }
  std::int8_t tmp[16];
  vst1q_s8(tmp, b);
  std::memcpy(dst, tmp, static_cast<std::size_t>(valid));
}

// The NEON microkernels' epilogue (one 16-channel block): zero point, clamp, store16 per pixel.
template <int MR, typename T>
inline void store_pixels(const int32x4_t (&acc)[static_cast<std::size_t>(MR)][4],
                         const detail::UkernelArgs<T>& a) noexcept {
  const int32x4_t zp = vdupq_n_s32(a.out_zp);
  const int32x4_t lo = vdupq_n_s32(a.act_min);
  const int32x4_t hi = vdupq_n_s32(a.act_max);
  detail::store_tile<MR, 1>(a, [&](int m, int /*n: 0*/, std::int8_t* dst, std::int32_t valid) {
    store16(acc[m], a.quant, zp, lo, hi, dst, valid);
  });
}

}  // namespace
}  // namespace edgegrasp::int8::kernels::neon
