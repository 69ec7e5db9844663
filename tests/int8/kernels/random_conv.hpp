#pragma once
// Test helper: random valid CONV2D problems (params + owned weights), biased towards the edges.

#include <algorithm>
#include <cstdint>
#include <vector>

#include "edgegrasp/int8/kernels/conv2d_params.hpp"
#include "edgegrasp/test_support/rng.hpp"

namespace edgegrasp::int8::test {

using Rng = test_support::Rng;

struct ConvProblem {
  kernels::Conv2dParams p;
  std::vector<std::int8_t> weights, input;
  std::vector<std::int32_t> bias, mult, shift, neg_mult, neg_shift;
  kernels::Conv2dWeights views() const { return {weights, bias, mult, shift, neg_mult, neg_shift}; }
};

inline std::int32_t random_multiplier(Rng& r) {
  switch (r() % 4) {
    case 0:
      return std::int32_t{1} << 30;  // bottom of the range
    case 1:
      return 0x7FFFFFFF;  // top of the range
    default:
      return r.range(std::int32_t{1} << 30, 0x7FFFFFFF);
  }
}

// Shapes stay small enough for qemu; `max_ch` bounds both channel counts.
inline ConvProblem random_conv(Rng& r, std::int32_t max_ch = 40, std::int32_t max_hw = 13) {
  ConvProblem c;
  auto& p = c.p;
  p.k_h = r.range(1, 5);
  p.k_w = (r() % 3 == 0) ? r.range(1, 5) : p.k_h;
  p.stride_h = r.range(1, std::min(2, p.k_h));
  p.stride_w = r.range(1, std::min(2, p.k_w));
  p.pad_top = r.range(0, p.k_h - 1);
  p.pad_bottom = r.range(0, p.k_h - 1);
  p.pad_left = r.range(0, p.k_w - 1);
  p.pad_right = r.range(0, p.k_w - 1);
  p.in_h = r.range(std::max(1, p.k_h - p.pad_top - p.pad_bottom), max_hw);
  p.in_w = r.range(std::max(1, p.k_w - p.pad_left - p.pad_right), max_hw);
  p.in_ch = (r() % 4 == 0) ? 3 : r.range(1, max_ch);
  p.out_ch = r.range(1, max_ch);
  const std::int32_t zps[] = {-128, 127, 0};
  p.in_zp = (r() % 3 == 0) ? zps[r() % 3] : r.range(-128, 127);
  p.out_zp = (r() % 3 == 0) ? zps[r() % 3] : r.range(-128, 127);
  p.activation = static_cast<kernels::Activation>(r() % 3);
  if (p.activation == kernels::Activation::kRelu) {
    p.act_min = p.out_zp;
    p.act_max = 127;
  } else if (r() % 3 == 0) {
    p.act_min = r.range(-128, 0);
    p.act_max = r.range(p.act_min, 127);
  }
  const auto taps = static_cast<std::size_t>(p.k_h * p.k_w * p.in_ch);
  const auto oc = static_cast<std::size_t>(p.out_ch);
  c.weights.resize(oc * taps);
  const bool saturate = r() % 4 == 0;  // all-extreme weights and inputs
  for (auto& w : c.weights) {
    w = static_cast<std::int8_t>(saturate ? ((r() & 1u) ? 127 : -127) : r.range(-127, 127));
  }
  c.input.resize(static_cast<std::size_t>(p.in_h * p.in_w * p.in_ch));
  for (auto& x : c.input) {
    x = static_cast<std::int8_t>(saturate ? ((r() & 1u) ? 127 : -128) : r.range(-128, 127));
  }
  for (std::size_t i = 0; i < oc; ++i) {
    c.bias.push_back(r.range(-(1 << 20), 1 << 20));
    c.mult.push_back(random_multiplier(r));
    // Small exponents saturate the output, large ones push it to zero: both ends matter.
    c.shift.push_back(r() % 5 == 0 ? (r() % 2 ? 0 : -31) : r.range(-14, -4));
    if (p.activation == kernels::Activation::kLeakyRelu) {
      c.neg_mult.push_back(random_multiplier(r));
      c.neg_shift.push_back(std::max(-31, c.shift.back() - r.range(0, 5)));
    } else {
      c.neg_mult.push_back(c.mult.back());
      c.neg_shift.push_back(c.shift.back());
    }
  }
  return c;
}

}  // namespace edgegrasp::int8::test
