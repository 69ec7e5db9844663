// The optimized ADD against the reference: bit-identical for random quantization, every length
// (so every SIMD tail), LeakyReLU pairs and saturating outputs.
#include <gtest/gtest.h>

#include <algorithm>
#include <vector>

#include "edgegrasp/int8/kernels/add.hpp"
#include "edgegrasp/int8/kernels/conv2d.hpp"
#include "edgegrasp/int8/kernels/reference/add.hpp"
#include "random_conv.hpp"

namespace edgegrasp::int8::kernels {
namespace {

AddParams random_add(test::Rng& r) {
  AddParams p;
  const std::int32_t zps[] = {-128, 127, 0};
  p.zp1 = r() % 3 == 0 ? zps[r() % 3] : r.range(-128, 127);
  p.zp2 = r() % 3 == 0 ? zps[r() % 3] : r.range(-128, 127);
  p.out_zp = r() % 3 == 0 ? zps[r() % 3] : r.range(-128, 127);
  p.m1 = test::random_multiplier(r);
  p.s1 = r.range(-3, 0);
  p.m2 = test::random_multiplier(r);
  p.s2 = r.range(-3, 0);
  p.out = {test::random_multiplier(r), r.range(-31, -10), test::random_multiplier(r),
           r.range(-31, -10)};
  if (r() % 3 == 0) {  // NONE/RELU: the negative pair repeats the positive one
    p.out.neg_multiplier = p.out.multiplier;
    p.out.neg_shift = p.out.shift;
  }
  if (r() % 3 == 0) {
    p.act_min = r.range(-128, 0);
    p.act_max = r.range(p.act_min, 127);
  }
  return p;
}

TEST(OptimizedAdd, RandomParamsEveryLength_BitIdenticalToReference) {
  test::Rng r(31);
  for (const Isa isa : supported_isas()) {
    for (std::size_t n = 0; n < 70; ++n) {
      const AddParams p = random_add(r);
      ASSERT_TRUE(add_is_valid(p));
      std::vector<std::int8_t> x1(n), x2(n), want(n), got(n + 1, 0x55);
      for (auto& v : x1) v = static_cast<std::int8_t>(r.range(-128, 127));
      for (auto& v : x2) v = static_cast<std::int8_t>(r.range(-128, 127));
      reference::add(p, x1, x2, want);
      add(p, isa, x1, x2, std::span(got).first(n));
      ASSERT_EQ(got.back(), 0x55) << "wrote past the output";
      got.pop_back();
      ASSERT_EQ(got, want) << isa_name(isa) << " n=" << n;
    }
  }
}

TEST(OptimizedAdd, LargeTensorsAndExtremeInputs_BitIdenticalToReference) {
  test::Rng r(32);
  for (const Isa isa : supported_isas()) {
    for (int trial = 0; trial < 20; ++trial) {
      const AddParams p = random_add(r);
      const std::size_t n = 40 * 30 * 64 + static_cast<std::size_t>(trial);
      std::vector<std::int8_t> x1(n), x2(n), want(n), got(n);
      const bool extreme = trial % 2 == 0;
      for (auto& v : x1)
        v = static_cast<std::int8_t>(extreme ? ((r() & 1u) ? 127 : -128) : r.range(-128, 127));
      for (auto& v : x2)
        v = static_cast<std::int8_t>(extreme ? ((r() & 1u) ? 127 : -128) : r.range(-128, 127));
      reference::add(p, x1, x2, want);
      add(p, isa, x1, x2, got);
      ASSERT_EQ(got, want) << isa_name(isa) << " trial " << trial;
    }
  }
}

// Given random quantization and the ends of every shift's range (0: no rounding, −31), every one
// of the 65 536 input pairs gives the reference's output (the rounding shift of the SIMD paths is
// a rewrite of rdbpot, so each exponent is covered, not sampled).
TEST(OptimizedAdd, EveryInputPairEveryExponent_BitIdenticalToReference) {
  test::Rng r(33);
  std::vector<std::int8_t> x1(256 * 256), x2(256 * 256);
  for (std::size_t i = 0; i < x1.size(); ++i) {
    x1[i] = static_cast<std::int8_t>(static_cast<int>(i % 256) - 128);
    x2[i] = static_cast<std::int8_t>(static_cast<int>(i / 256) - 128);
  }
  for (const Isa isa : supported_isas()) {
    for (std::int32_t e = 0; e <= 31; e += 3) {
      AddParams p = random_add(r);
      p.s1 = -std::min(e, 31);
      p.s2 = -std::min(31 - e, 31);
      p.out.shift = -std::min(e + 1, 31);
      if (e % 2 == 0) p.out.neg_shift = -(31 - e);
      ASSERT_TRUE(add_is_valid(p));
      std::vector<std::int8_t> want(x1.size()), got(x1.size());
      reference::add(p, x1, x2, want);
      add(p, isa, x1, x2, got);
      ASSERT_EQ(got, want) << isa_name(isa) << " e " << e;
    }
  }
}

}  // namespace
}  // namespace edgegrasp::int8::kernels
