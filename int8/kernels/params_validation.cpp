#include <cstddef>

#include "edgegrasp/int8/kernels/add_params.hpp"
#include "edgegrasp/int8/kernels/conv2d_params.hpp"

namespace edgegrasp::int8::kernels {
namespace {

bool quant_ok(std::int32_t m, std::int32_t s) noexcept {
  return m >= kMinMultiplier && s >= kMinShift && s <= kMaxShift;  // m < 2^31 by type
}
bool zp_ok(std::int32_t zp) noexcept {
  return zp >= -128 && zp <= 127;
}
bool clamp_ok(std::int32_t lo, std::int32_t hi) noexcept {
  return -128 <= lo && lo <= hi && hi <= 127;
}

}  // namespace

bool conv2d_is_valid(const Conv2dParams& p, const Conv2dWeights& w) noexcept {
  if (p.in_h < 1 || p.in_w < 1 || p.in_ch < 1 || p.out_ch < 1) return false;
  if (p.in_ch > 1024 || p.out_ch > 1024 || p.in_h > 65536 || p.in_w > 65536) return false;
  if (p.k_h < 1 || p.k_w < 1 || p.k_h > 16 || p.k_w > 16) return false;
  if (p.stride_h < 1 || p.stride_w < 1 || p.stride_h > p.k_h || p.stride_w > p.k_w) return false;
  if (p.pad_top < 0 || p.pad_bottom < 0 || p.pad_left < 0 || p.pad_right < 0) return false;
  if (p.pad_top >= p.k_h || p.pad_bottom >= p.k_h || p.pad_left >= p.k_w || p.pad_right >= p.k_w) {
    return false;
  }
  if (p.k_h * p.k_w * p.in_ch > 65536) return false;  // the accumulator budget
  if (!zp_ok(p.in_zp) || !zp_ok(p.out_zp) || !clamp_ok(p.act_min, p.act_max)) return false;
  if (p.activation != Activation::kNone && p.activation != Activation::kRelu &&
      p.activation != Activation::kLeakyRelu) {
    return false;
  }
  if (conv2d_out_h(p) < 1 || conv2d_out_w(p) < 1) return false;
  const auto oc = static_cast<std::size_t>(p.out_ch);
  const std::size_t taps = static_cast<std::size_t>(p.k_h) * static_cast<std::size_t>(p.k_w) *
                           static_cast<std::size_t>(p.in_ch);
  if (w.weights.size() != oc * taps || w.bias.size() != oc || w.multiplier.size() != oc ||
      w.shift.size() != oc || w.neg_multiplier.size() != oc || w.neg_shift.size() != oc) {
    return false;
  }
  for (std::size_t c = 0; c < oc; ++c) {
    if (!quant_ok(w.multiplier[c], w.shift[c]) || !quant_ok(w.neg_multiplier[c], w.neg_shift[c])) {
      return false;
    }
  }
  for (const std::int8_t v : w.weights) {
    if (v == -128) return false;
  }
  return true;
}

bool add_is_valid(const AddParams& p) noexcept {
  return zp_ok(p.zp1) && zp_ok(p.zp2) && zp_ok(p.out_zp) && clamp_ok(p.act_min, p.act_max) &&
         quant_ok(p.m1, p.s1) && quant_ok(p.m2, p.s2) && quant_ok(p.out.multiplier, p.out.shift) &&
         quant_ok(p.out.neg_multiplier, p.out.neg_shift);
}

}  // namespace edgegrasp::int8::kernels
