#include "edgegrasp/int8/kernels/reference/conv2d.hpp"

#include <gtest/gtest.h>

#include <vector>

namespace edgegrasp::int8::kernels {
namespace {

struct One {
  std::vector<std::int8_t> w{3};
  std::vector<std::int32_t> bias{4}, mult{1 << 30}, shift{0}, neg_mult{1 << 30}, neg_shift{-2};
  Conv2dWeights views() const { return {w, bias, mult, shift, neg_mult, neg_shift}; }
};

// 1×1 conv, in_zp −2, w 3, bias 4, m = 0.5, out_zp 5.
//   x = 10:  acc = 4 + 12·3 = 40 → 20 → 25.
//   x = −10: acc = 4 − 8·3 = −20; LEAKY_RELU uses the negative pair m = 2^30·2^(−2−31) = 1/8:
//            srdhm(−20, 2^30) = −10, rdbpot(−10, 2) = −3 (−2.5 away from zero) → 5 − 3 = 2.
TEST(ReferenceConv2d, OneByOne_WorkedValues) {
  const One one;
  Conv2dParams p;
  p.in_h = p.in_w = p.in_ch = p.out_ch = 1;
  p.in_zp = -2;
  p.out_zp = 5;
  p.activation = Activation::kLeakyRelu;
  ASSERT_TRUE(conv2d_is_valid(p, one.views()));
  std::vector<std::int8_t> out(1);
  const std::vector<std::int8_t> pos{10}, neg{-10};
  reference::conv2d(p, one.views(), pos, out);
  EXPECT_EQ(out[0], 25);
  reference::conv2d(p, one.views(), neg, out);
  EXPECT_EQ(out[0], 2);
  // RELU: act_min = out_zp clamps the negative side to the zero point.
  p.activation = Activation::kRelu;
  p.act_min = p.out_zp;
  One relu;
  relu.neg_mult = relu.mult;
  relu.neg_shift = relu.shift;
  reference::conv2d(p, relu.views(), neg, out);
  EXPECT_EQ(out[0], 5);
}

// 3×3 kernel, pad 1 on every side, 1×1 input: only the centre tap sees the input, the other
// eight read the zero point and contribute nothing. Stride 2 on a 3×3 input with pad 1 gives 2×2.
TEST(ReferenceConv2d, Padding_ContributesZeroAndShapesFollowTheFormula) {
  Conv2dParams p;
  p.in_h = p.in_w = 1;
  p.in_ch = p.out_ch = 1;
  p.k_h = p.k_w = 3;
  p.pad_top = p.pad_bottom = p.pad_left = p.pad_right = 1;
  p.in_zp = 7;
  std::vector<std::int8_t> w(9, 100);
  w[4] = 1;
  const std::vector<std::int32_t> bias{0}, mult{0x7FFFFFFF}, shift{0};
  const Conv2dWeights cw{w, bias, mult, shift, mult, shift};
  ASSERT_TRUE(conv2d_is_valid(p, cw));
  std::vector<std::int8_t> out(1);
  reference::conv2d(p, cw, std::vector<std::int8_t>{17}, out);
  EXPECT_EQ(out[0], 10);  // (17 − 7)·1 · (2^31 − 1)/2^31 → 10
  p.in_h = p.in_w = 3;
  p.stride_h = p.stride_w = 2;
  EXPECT_EQ(conv2d_out_h(p), 2);
  EXPECT_EQ(conv2d_out_w(p), 2);
  p.stride_h = p.stride_w = 1;
  p.pad_bottom = p.pad_right = 0;
  EXPECT_EQ(conv2d_out_h(p), 2);
}

TEST(ReferenceConv2d, Validity_RefusesOutOfRangeParams) {
  Conv2dParams p;
  p.in_h = p.in_w = p.in_ch = p.out_ch = 1;
  std::vector<std::int8_t> w{1};
  std::vector<std::int32_t> bias{0}, mult{1 << 30}, shift{0};
  const Conv2dWeights cw{w, bias, mult, shift, mult, shift};
  EXPECT_TRUE(conv2d_is_valid(p, cw));
  Conv2dParams q = p;
  q.pad_top = 1;  // pad must be < k
  EXPECT_FALSE(conv2d_is_valid(q, cw));
  q = p;
  q.in_zp = 128;
  EXPECT_FALSE(conv2d_is_valid(q, cw));
  q = p;
  q.stride_h = 2;  // stride ≤ k
  EXPECT_FALSE(conv2d_is_valid(q, cw));
  std::vector<std::int32_t> low{(1 << 30) - 1};
  EXPECT_FALSE(conv2d_is_valid(p, {w, bias, low, shift, mult, shift}));
  std::vector<std::int32_t> pos_shift{1};
  EXPECT_FALSE(conv2d_is_valid(p, {w, bias, mult, pos_shift, mult, shift}));
  std::vector<std::int8_t> w128{-128};
  EXPECT_FALSE(conv2d_is_valid(p, {w128, bias, mult, shift, mult, shift}));
  q = p;
  q.in_ch = 1024;
  q.k_h = q.k_w = 9;  // 81·1024 taps > 65 536
  q.in_h = q.in_w = 9;
  std::vector<std::int8_t> big(81 * 1024, 1);
  EXPECT_FALSE(conv2d_is_valid(q, {big, bias, mult, shift, mult, shift}));
}

}  // namespace
}  // namespace edgegrasp::int8::kernels
