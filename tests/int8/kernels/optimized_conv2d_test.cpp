// Every optimized Isa this CPU supports against the reference: bit-identical on random shapes.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "edgegrasp/int8/kernels/conv2d.hpp"
#include "edgegrasp/int8/kernels/reference/conv2d.hpp"
#include "random_conv.hpp"

namespace edgegrasp::int8::kernels {
namespace {

struct AlignedBuffer {
  explicit AlignedBuffer(std::size_t n)
      : size(n),
        data(static_cast<std::byte*>(std::aligned_alloc(
            kKernelAlignment, (n + kKernelAlignment - 1) / kKernelAlignment * kKernelAlignment +
                                  kKernelAlignment))) {}
  ~AlignedBuffer() { std::free(data); }
  AlignedBuffer(const AlignedBuffer&) = delete;
  AlignedBuffer& operator=(const AlignedBuffer&) = delete;
  std::span<std::byte> span() { return {data, size}; }
  std::size_t size;
  std::byte* data;
};

void expect_same_as_reference(const test::ConvProblem& c, Isa isa, const char* what) {
  ASSERT_TRUE(conv2d_is_valid(c.p, c.views()));
  std::vector<std::int8_t> want(conv2d_out_elements(c.p));
  reference::conv2d(c.p, c.views(), c.input, want);
  AlignedBuffer packed(conv2d_packed_bytes(c.p, isa));
  conv2d_pack(c.p, c.views(), isa, packed.span());
  AlignedBuffer scratch(conv2d_scratch_bytes(c.p, isa));
  // Poison the output to catch unwritten elements; one guard byte after it catches overruns.
  std::vector<std::int8_t> got(want.size() + 1, 0x55);
  conv2d(c.p, isa, packed.span(), c.input, std::span(got).first(want.size()), scratch.span());
  ASSERT_EQ(got.back(), 0x55) << "wrote past the output";
  got.pop_back();
  const auto& p = c.p;
  ASSERT_EQ(got, want) << isa_name(isa) << " " << what << ": in " << p.in_h << "x" << p.in_w << "x"
                       << p.in_ch << " out_ch " << p.out_ch << " k " << p.k_h << "x" << p.k_w
                       << " s " << p.stride_h << "x" << p.stride_w << " pad " << p.pad_top
                       << p.pad_bottom << p.pad_left << p.pad_right << " zp " << p.in_zp << "/"
                       << p.out_zp << " act " << static_cast<int>(p.activation);
}

TEST(OptimizedConv2d, EverySupportedIsa_IsListed) {
  const std::vector<Isa> isas = supported_isas();
  ASSERT_FALSE(isas.empty());
  EXPECT_EQ(isas.front(), best_isa());
  std::string names;
  for (const Isa isa : isas) names += std::string(isa_name(isa)) + " ";
  std::cout << "supported: " << names << "\n";  // the cross runs' logs show what was tested
  RecordProperty("isas", names);
}

TEST(OptimizedConv2d, RandomShapes_BitIdenticalToReference) {
  for (const Isa isa : supported_isas()) {
    test::Rng r(2024);
    for (int i = 0; i < 150; ++i) expect_same_as_reference(test::random_conv(r), isa, "random");
  }
}

// Given a scratch full of garbage, when only the padded rows conv2d_rows_input names for output
// rows [a, b) are filled and conv2d_rows runs [a, b), then those rows equal the reference and no
// other output row is written: what a worker with a scratch of its own relies on.
TEST(OptimizedConv2d, RowsFromOnlyTheirInputRows_BitIdenticalToReference) {
  for (const Isa isa : supported_isas()) {
    test::Rng r(77);
    for (int i = 0; i < 60; ++i) {
      const test::ConvProblem c = test::random_conv(r);
      const Conv2dParams& p = c.p;
      ASSERT_TRUE(conv2d_is_valid(p, c.views()));
      std::vector<std::int8_t> want(conv2d_out_elements(p));
      reference::conv2d(p, c.views(), c.input, want);
      AlignedBuffer packed(conv2d_packed_bytes(p, isa));
      conv2d_pack(p, c.views(), isa, packed.span());
      AlignedBuffer scratch(conv2d_scratch_bytes(p, isa));
      const std::int32_t out_h = conv2d_out_h(p);
      const std::size_t row = want.size() / static_cast<std::size_t>(out_h);
      const std::int32_t a = r.range(0, out_h - 1);
      const std::int32_t b = r.range(a + 1, out_h);
      const RowRange in = conv2d_rows_input(p, a, b);
      ASSERT_GE(in.begin, 0);
      ASSERT_LE(in.end, conv2d_padded_rows(p));
      std::fill(scratch.data, scratch.data + scratch.size, std::byte{0xA5});
      conv2d_pad(p, isa, c.input, scratch.span(), in.begin, in.end);
      std::vector<std::int8_t> got(want.size(), 0x55);
      conv2d_rows(p, isa, packed.span(), scratch.span(), got, a, b);
      for (std::int32_t y = 0; y < out_h; ++y) {
        const auto first = static_cast<std::ptrdiff_t>(static_cast<std::size_t>(y) * row);
        const std::vector<std::int8_t> got_row(
            got.begin() + first, got.begin() + first + static_cast<std::ptrdiff_t>(row));
        if (y >= a && y < b) {
          const std::vector<std::int8_t> want_row(
              want.begin() + first, want.begin() + first + static_cast<std::ptrdiff_t>(row));
          ASSERT_EQ(got_row, want_row)
              << isa_name(isa) << " case " << i << " row " << y << " of [" << a << ", " << b << ")";
        } else {
          ASSERT_EQ(got_row, std::vector<std::int8_t>(row, 0x55))
              << isa_name(isa) << " case " << i << " wrote row " << y;
        }
      }
    }
  }
}

TEST(OptimizedConv2d, WideLayers_BitIdenticalToReference) {
  // Channel counts that fill several 16-channel blocks and the 4-block VNNI tile, with tails.
  for (const Isa isa : supported_isas()) {
    test::Rng r(77);
    for (int i = 0; i < 12; ++i) {
      test::ConvProblem c = test::random_conv(r, 70, 9);
      expect_same_as_reference(c, isa, "wide");
    }
  }
}

TEST(OptimizedConv2d, EdgeCases_BitIdenticalToReference) {
  for (const Isa isa : supported_isas()) {
    test::Rng r(5);
    // 1×1 kernels on odd sizes; stride 2 with odd input; 16 and 17 channels; the first layer's
    // 3 input channels.
    for (const auto [k, s, ih, iw, ic, oc] :
         {std::array{1, 1, 7, 5, 1, 1}, std::array{1, 1, 3, 11, 16, 17},
          std::array{3, 2, 9, 7, 3, 16}, std::array{3, 2, 11, 13, 8, 33},
          std::array{5, 2, 10, 7, 3, 24}, std::array{2, 2, 5, 5, 4, 64}}) {
      test::ConvProblem c = test::random_conv(r);
      c.p.k_h = c.p.k_w = k;
      c.p.stride_h = c.p.stride_w = s;
      c.p.pad_top = c.p.pad_left = k / 2;
      c.p.pad_bottom = c.p.pad_right = (k - 1) / 2;
      c.p.in_h = ih;
      c.p.in_w = iw;
      c.p.in_ch = ic;
      c.p.out_ch = oc;
      // Regenerate the data for the new shape, keeping the random quantization.
      test::Rng d(static_cast<std::uint32_t>(k * 100 + oc));
      c.weights.resize(static_cast<std::size_t>(oc * k * k * ic));
      for (auto& w : c.weights) w = static_cast<std::int8_t>(d.range(-127, 127));
      c.input.resize(static_cast<std::size_t>(ih * iw * ic));
      for (auto& x : c.input) x = static_cast<std::int8_t>(d.range(-128, 127));
      const auto n = static_cast<std::size_t>(oc);
      c.bias.resize(n, 1000);
      c.mult.resize(n, 1 << 30);
      c.shift.resize(n, -8);
      c.neg_mult.resize(n, 0x7FFFFFFF);
      c.neg_shift.resize(n, -10);
      for (const std::int32_t zp : {-128, 127}) {
        c.p.in_zp = zp;
        c.p.out_zp = -zp - 1;
        if (c.p.activation == Activation::kRelu) c.p.act_min = c.p.out_zp;
        expect_same_as_reference(c, isa, "edge");
      }
    }
  }
}

// Given every output width 1 … 13 and channel counts with 1 … 7 blocks of 16 (full and partial),
// when each variant runs, then it matches the reference: this calls every pixel remainder of an
// MR ≤ 6 tile (13 = 2·6 + 1), every block remainder of an NB ≤ 4 tile after a full one, and the
// masked store of a partial block, on every Isa (the random shapes hit them only by chance).
TEST(OptimizedConv2d, EveryTileRemainder_BitIdenticalToReference) {
  for (const Isa isa : supported_isas()) {
    test::Rng r(15);
    for (std::int32_t out_w = 1; out_w <= 13; ++out_w) {
      for (const std::int32_t oc : {1, 15, 16, 17, 33, 48, 49, 64, 65, 81, 100, 112}) {
        test::ConvProblem c = test::random_conv(r);
        c.p.k_h = c.p.k_w = 3;
        c.p.stride_h = c.p.stride_w = 1;
        c.p.pad_top = c.p.pad_bottom = c.p.pad_left = c.p.pad_right = 1;
        c.p.in_h = 2;
        c.p.in_w = out_w;
        c.p.in_ch = 5;
        c.p.out_ch = oc;
        test::Rng d(static_cast<std::uint32_t>(out_w * 1000 + oc));
        c.weights.resize(static_cast<std::size_t>(oc * 9 * 5));
        for (auto& w : c.weights) w = static_cast<std::int8_t>(d.range(-127, 127));
        c.input.resize(static_cast<std::size_t>(2 * out_w * 5));
        for (auto& x : c.input) x = static_cast<std::int8_t>(d.range(-128, 127));
        const auto n = static_cast<std::size_t>(oc);
        c.bias.assign(n, -300);
        c.mult.assign(n, 0x5A827999);
        c.shift.assign(n, -7);
        c.neg_mult.assign(n, 0x40000000);
        c.neg_shift.assign(n, -9);
        ASSERT_EQ(conv2d_out_w(c.p), out_w);
        expect_same_as_reference(c, isa, "tile remainder");
      }
    }
  }
}

// Largest accumulators the format allows in magnitude: every tap at |x − zp| = 255, |w| = 127,
// with signs aligned; the output saturates at the clamp bounds.
TEST(OptimizedConv2d, SaturatedAccumulators_BitIdenticalToReference) {
  for (const Isa isa : supported_isas()) {
    for (const int sign : {1, -1}) {
      test::Rng r(9);
      test::ConvProblem c = test::random_conv(r);
      c.p.k_h = c.p.k_w = 3;
      c.p.stride_h = c.p.stride_w = 1;
      c.p.pad_top = c.p.pad_bottom = c.p.pad_left = c.p.pad_right = 0;
      c.p.in_h = c.p.in_w = 5;
      c.p.in_ch = 64;
      c.p.out_ch = 20;
      c.p.in_zp = sign > 0 ? -128 : 127;
      c.p.activation = Activation::kLeakyRelu;
      c.p.act_min = -128;
      c.p.act_max = 127;
      c.input.assign(5 * 5 * 64, static_cast<std::int8_t>(sign > 0 ? 127 : -128));
      c.weights.assign(20 * 9 * 64, 127);
      for (std::size_t i = 0; i < c.weights.size(); i += 3) c.weights[i] = -127;
      c.bias.assign(20, 0);
      c.mult.assign(20, 0x7FFFFFFF);
      c.shift.assign(20, 0);
      c.neg_mult.assign(20, 1 << 30);
      c.neg_shift.assign(20, -31);
      expect_same_as_reference(c, isa, "saturated");
    }
  }
}

// The neon-mull kernel's int16 step holds two products: exact only while no weight is −128
// (2·128·127 = 32 512 fits int16, 2·128·128 = 32 768 does not). conv2d_is_valid is that guard:
// every caller packs only convs it accepts.
TEST(OptimizedConv2d, WeightOfMinus128_IsRefused_AsTheMullBudgetNeeds) {
  test::Rng r(31);
  test::ConvProblem c = test::random_conv(r);
  ASSERT_TRUE(conv2d_is_valid(c.p, c.views()));
  c.weights[c.weights.size() / 2] = -128;
  EXPECT_FALSE(conv2d_is_valid(c.p, c.views()));
}

// The budget's extreme in both signs: every input −128 (a zero point of 127 makes |x − zp| 255
// for the reference) and weights ±127, so every int16 lane of neon-mull holds ±32 512.
TEST(OptimizedConv2d, MullBudgetExtremes_BitIdenticalToReference) {
  for (const Isa isa : supported_isas()) {
    for (const std::int8_t wv : {std::int8_t{127}, std::int8_t{-127}}) {
      test::Rng r(13);
      test::ConvProblem c = test::random_conv(r);
      c.p.k_h = c.p.k_w = 3;
      c.p.stride_h = c.p.stride_w = 1;
      c.p.pad_top = c.p.pad_bottom = c.p.pad_left = c.p.pad_right = 1;
      c.p.in_h = c.p.in_w = 6;
      c.p.in_ch = 36;
      c.p.out_ch = 18;
      c.p.in_zp = 127;
      c.input.assign(6 * 6 * 36, std::int8_t{-128});
      c.weights.assign(18 * 9 * 36, wv);
      c.bias.assign(18, 0);
      c.mult.assign(18, 1 << 30);
      c.shift.assign(18, -12);
      c.neg_mult.assign(18, 1 << 30);
      c.neg_shift.assign(18, -12);
      ASSERT_TRUE(conv2d_is_valid(c.p, c.views()));
      expect_same_as_reference(c, isa, "mull budget");
    }
  }
}

}  // namespace
}  // namespace edgegrasp::int8::kernels
