#include "edgegrasp/int8/kernels/reference/add.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "random_conv.hpp"

namespace edgegrasp::int8::kernels {
namespace {

// Equal scales s: m1 = m2 = s / (2s) = 0.5 = (2^30, 0); m_out = 2s / (2^20 s) = 2^−19 =
// (2^30, −18). x1 − zp1 = 10, x2 − zp2 = 20: a = 10·2^19, b = 20·2^19, sum·2^−19 = 30.
TEST(ReferenceAdd, EqualScales_AddsTheRealValues) {
  AddParams p;
  p.zp1 = -5;
  p.zp2 = 3;
  p.out_zp = -1;
  p.m1 = p.m2 = 1 << 30;
  p.s1 = p.s2 = 0;
  p.out = {1 << 30, -18, 1 << 30, -18};
  ASSERT_TRUE(add_is_valid(p));
  const std::vector<std::int8_t> x1{5, -128, 127}, x2{23, 3, 127};
  std::vector<std::int8_t> out(3);
  reference::add(p, x1, x2, out);
  EXPECT_EQ(out[0], 29);    // −1 + 10 + 20
  EXPECT_EQ(out[1], -124);  // −1 − 123 + 0
  EXPECT_EQ(out[2], 127);   // −1 + 132 + 124 saturates
}

// Random scales: the integer result stays within one step of the real sum.
TEST(ReferenceAdd, RandomScales_WithinOneStepOfTheRealSum) {
  test::Rng r(8);
  for (int trial = 0; trial < 200; ++trial) {
    const double s1 = std::ldexp(1.0 + (r() % 1000) / 1000.0, -r.range(3, 9));
    const double s2 = std::ldexp(1.0 + (r() % 1000) / 1000.0, -r.range(3, 9));
    const double so = std::ldexp(1.0 + (r() % 1000) / 1000.0, -r.range(1, 6));
    const double big = 2.0 * std::max(s1, s2);
    const auto quant = [](double m, std::int32_t& mult, std::int32_t& shift) {
      int e = 0;
      const double f = std::frexp(m, &e);  // m = f·2^e, f in [0.5, 1)
      auto q = static_cast<std::int64_t>(std::llround(f * 2147483648.0));
      if (q == (std::int64_t{1} << 31)) {
        q /= 2;
        ++e;
      }
      mult = static_cast<std::int32_t>(q);
      shift = e;
    };
    AddParams p;
    p.zp1 = r.range(-128, 127);
    p.zp2 = r.range(-128, 127);
    p.out_zp = r.range(-20, 20);
    quant(s1 / big, p.m1, p.s1);
    quant(s2 / big, p.m2, p.s2);
    quant(big / (1 << 20) / so, p.out.multiplier, p.out.shift);
    p.out.neg_multiplier = p.out.multiplier;
    p.out.neg_shift = p.out.shift;
    if (p.out.shift > 0 || p.out.shift < -31) continue;  // real factor ≥ 1: not representable
    ASSERT_TRUE(add_is_valid(p));
    std::vector<std::int8_t> x1(64), x2(64), out(64);
    for (auto& v : x1) v = static_cast<std::int8_t>(r.range(-128, 127));
    for (auto& v : x2) v = static_cast<std::int8_t>(r.range(-128, 127));
    reference::add(p, x1, x2, out);
    for (std::size_t i = 0; i < 64; ++i) {
      const double real = (s1 * (x1[i] - p.zp1) + s2 * (x2[i] - p.zp2)) / so + p.out_zp;
      const double clamped = std::clamp(real, -128.0, 127.0);
      EXPECT_LE(std::abs(out[i] - clamped), 1.01) << trial;
    }
  }
}

}  // namespace
}  // namespace edgegrasp::int8::kernels
