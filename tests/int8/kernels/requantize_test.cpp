#include "edgegrasp/int8/kernels/requantize.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "random_conv.hpp"

namespace edgegrasp::int8::kernels {
namespace {

TEST(Requantize, Srdhm_MatchesWorkedValues) {
  // 2^30 is 0.5 in Q31: srdhm(x, 2^30) = round(x / 2).
  EXPECT_EQ(srdhm(40, 1 << 30), 20);
  EXPECT_EQ(srdhm(3, 1 << 30), 2);    // 1.5 -> 2
  EXPECT_EQ(srdhm(-3, 1 << 30), -1);  // -1.5: (−3·2^30 + 1 − 2^30) / 2^31 truncates to −1
  EXPECT_EQ(srdhm(-5, 1 << 30), -2);  // -2.5 -> -2 likewise
  EXPECT_EQ(
      srdhm(std::numeric_limits<std::int32_t>::min(), std::numeric_limits<std::int32_t>::min()),
      std::numeric_limits<std::int32_t>::max());
}

TEST(Requantize, Rdbpot_RoundsHalfAwayFromZero) {
  EXPECT_EQ(rdbpot(10, 2), 3);    // 2.5 -> 3
  EXPECT_EQ(rdbpot(-10, 2), -3);  // -2.5 -> -3
  EXPECT_EQ(rdbpot(9, 2), 2);     // 2.25
  EXPECT_EQ(rdbpot(-9, 2), -2);
  EXPECT_EQ(rdbpot(-11, 2), -3);  // -2.75
  EXPECT_EQ(rdbpot(7, 0), 7);
  EXPECT_EQ(rdbpot(std::numeric_limits<std::int32_t>::max(), 31), 1);
  EXPECT_EQ(rdbpot(std::numeric_limits<std::int32_t>::min(), 31), -1);
}

TEST(Requantize, Requantize_ApproximatesTheRealFactor) {
  test::Rng r(3);
  for (int i = 0; i < 20000; ++i) {
    const std::int32_t x = r.range(-(1 << 24), 1 << 24);
    const std::int32_t m = r.range(1 << 30, 0x7FFFFFFF);
    const std::int32_t s = r.range(-31, 0);
    const double real = static_cast<double>(x) * m * std::ldexp(1.0, s - 31);
    // Two roundings: at most one unit off the real product.
    EXPECT_LE(std::abs(requantize(x, m, s) - real), 1.0) << x << " " << m << " " << s;
  }
}

// The SIMD paths' formulation of srdhm must equal the reference for every valid multiplier.
TEST(Requantize, FloorForm_EqualsSrdhmForValidMultipliers) {
  constexpr std::int32_t kMin = std::numeric_limits<std::int32_t>::min();
  constexpr std::int32_t kMax = std::numeric_limits<std::int32_t>::max();
  const std::int32_t edges_a[] = {kMin, kMin + 1, -(1 << 30), -3, -2,      -1,
                                  0,    1,        2,          3,  1 << 30, kMax};
  const std::int32_t edges_b[] = {1 << 30, (1 << 30) + 1, kMax - 1, kMax};
  for (const std::int32_t a : edges_a) {
    for (const std::int32_t b : edges_b)
      EXPECT_EQ(srdhm_floor_form(a, b), srdhm(a, b)) << a << " " << b;
  }
  test::Rng r(4);
  for (int i = 0; i < 200000; ++i) {
    const auto a = static_cast<std::int32_t>(r());
    const std::int32_t b = r.range(1 << 30, kMax);
    ASSERT_EQ(srdhm_floor_form(a, b), srdhm(a, b)) << a << " " << b;
  }
}

}  // namespace
}  // namespace edgegrasp::int8::kernels
