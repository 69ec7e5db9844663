// CONV2D + ADD fused (kernels::conv2d_add, the graph runner's fused steps) against the unfused
// path: bit-identical on every Isa, for random shapes (pixel and channel-block tails of every
// tile), random ADD quantization on either input, split rows, and whole models.
#include <gtest/gtest.h>

#include <algorithm>
#include <memory>
#include <string>
#include <vector>

#include "../kernels/random_conv.hpp"
#include "edgegrasp/int8/kernels/add.hpp"
#include "edgegrasp/int8/kernels/conv2d.hpp"
#include "edgegrasp/int8/kernels/reference/add.hpp"
#include "edgegrasp/int8/kernels/reference/conv2d.hpp"
#include "edgegrasp/int8/model/graph_runner.hpp"
#include "edgegrasp/int8/model/model_loader.hpp"
#include "edgegrasp/test_support/golden_files.hpp"

namespace edgegrasp::int8::kernels {
namespace {

// kKernelAlignment-aligned bytes, as the kernels require of packed weights and scratch.
class Aligned {
 public:
  explicit Aligned(std::size_t n) : bytes_(n + kKernelAlignment), size_(n) {}
  std::span<std::byte> span() {
    void* p = bytes_.data();
    std::size_t space = bytes_.size();
    return {static_cast<std::byte*>(std::align(kKernelAlignment, size_, p, space)), size_};
  }

 private:
  std::vector<std::byte> bytes_;
  std::size_t size_;
};

// The ADD's quantization over its whole valid range: both shifts of section 1 down to −31, the
// LeakyReLU pair or the repeated one, a clamp or none.
AddParams random_add_params(test::Rng& r) {
  AddParams p;
  p.zp1 = r.range(-128, 127);
  p.zp2 = r.range(-128, 127);
  p.out_zp = r.range(-128, 127);
  p.m1 = test::random_multiplier(r);
  p.s1 = r() % 4 == 0 ? r.range(-31, 0) : r.range(-3, -1);
  p.m2 = test::random_multiplier(r);
  p.s2 = r() % 4 == 0 ? r.range(-31, 0) : r.range(-3, -1);
  p.out = {test::random_multiplier(r), r.range(-31, -8), test::random_multiplier(r),
           r.range(-31, -8)};
  if (r() % 2 == 0) {
    p.out.neg_multiplier = p.out.multiplier;
    p.out.neg_shift = p.out.shift;
  }
  if (r() % 3 == 0) {
    p.act_min = r.range(-128, 0);
    p.act_max = r.range(p.act_min, 127);
  }
  return p;
}

std::string describe(const Conv2dParams& p, Isa isa, bool conv_is_in1) {
  return std::string(isa_name(isa)) + ": in " + std::to_string(p.in_h) + "x" +
         std::to_string(p.in_w) + "x" + std::to_string(p.in_ch) + " out_ch " +
         std::to_string(p.out_ch) + " k " + std::to_string(p.k_h) + "x" + std::to_string(p.k_w) +
         " s " + std::to_string(p.stride_h) + "x" + std::to_string(p.stride_w) +
         (conv_is_in1 ? " conv=x1" : " conv=x2");
}

// Given a random conv and ADD, when the pair runs fused (whole, and in a random split of the
// output rows), then the output equals the reference conv then the reference ADD, and equals the
// unfused optimized conv2d then add, bit for bit, with nothing written past the output.
void expect_fused_equals_unfused(test::Rng& r, const test::ConvProblem& c, Isa isa) {
  const Conv2dParams& p = c.p;
  ASSERT_TRUE(conv2d_is_valid(p, c.views()));
  const FusedAdd fa{random_add_params(r), r() % 2 == 0};
  ASSERT_TRUE(add_is_valid(fa.params));
  SCOPED_TRACE(describe(p, isa, fa.conv_is_in1));
  const std::size_t n = conv2d_out_elements(p);
  std::vector<std::int8_t> other(n);
  for (auto& v : other) v = static_cast<std::int8_t>(r.range(-128, 127));
  const auto add_with = [&](auto&& add_fn, std::span<const std::int8_t> conv_out,
                            std::span<std::int8_t> out) {
    if (fa.conv_is_in1) {
      add_fn(conv_out, std::span<const std::int8_t>(other), out);
    } else {
      add_fn(std::span<const std::int8_t>(other), conv_out, out);
    }
  };

  // The oracle: the reference kernels, unfused.
  std::vector<std::int8_t> conv_ref(n), want(n);
  reference::conv2d(p, c.views(), c.input, conv_ref);
  add_with([&](auto x1, auto x2, auto out) { reference::add(fa.params, x1, x2, out); }, conv_ref,
           want);

  Aligned packed(conv2d_packed_bytes(p, isa));
  conv2d_pack(p, c.views(), isa, packed.span());
  Aligned scratch(conv2d_scratch_bytes(p, isa));

  // The unfused optimized path.
  std::vector<std::int8_t> conv_opt(n), unfused(n);
  conv2d(p, isa, packed.span(), c.input, conv_opt, scratch.span());
  add_with([&](auto x1, auto x2, auto out) { add(fa.params, isa, x1, x2, out); }, conv_opt,
           unfused);
  ASSERT_EQ(unfused, want) << "unfused optimized path";

  // Fused, one shot. A poisoned output catches unwritten elements, a guard byte overruns.
  std::vector<std::int8_t> got(n + 1, 0x55);
  conv2d_add(p, isa, packed.span(), c.input, fa, other, std::span(got).first(n), scratch.span());
  ASSERT_EQ(got.back(), 0x55) << "wrote past the output";
  got.pop_back();
  ASSERT_EQ(got, want) << "fused";

  // Fused in two phases over a random split of the rows (as the worker threads run it).
  std::vector<std::int8_t> split(n + 1, 0x33);
  conv2d_pad(p, isa, c.input, scratch.span(), 0, conv2d_padded_rows(p));
  const std::int32_t out_h = conv2d_out_h(p);
  for (std::int32_t y = 0; y < out_h;) {
    const std::int32_t end = std::min(out_h, y + r.range(1, 3));
    conv2d_rows_add(p, isa, packed.span(), scratch.span(), fa, other, std::span(split).first(n), y,
                    end);
    y = end;
  }
  ASSERT_EQ(split.back(), 0x33) << "wrote past the output";
  split.pop_back();
  ASSERT_EQ(split, want) << "fused, split rows";
}

TEST(FusedConvAdd, RandomShapesEveryIsa_BitIdenticalToConvThenAdd) {
  test::Rng r(1501);
  for (const Isa isa : supported_isas()) {
    for (int trial = 0; trial < 120; ++trial) {
      expect_fused_equals_unfused(r, test::random_conv(r), isa);
      if (HasFatalFailure()) return;
    }
  }
}

// Wide outputs: more channel blocks than any tile holds (VNNI's 4, the others' 1), with a partial
// last block, and rows wider than every MR, so every pixel × block tail of the tile loop runs.
TEST(FusedConvAdd, WideTilesAndRemainders_BitIdenticalToConvThenAdd) {
  test::Rng r(1502);
  for (const Isa isa : supported_isas()) {
    for (int trial = 0; trial < 16; ++trial) {
      test::ConvProblem c = test::random_conv(r, 90, 15);
      expect_fused_equals_unfused(r, c, isa);
      if (HasFatalFailure()) return;
    }
  }
}

}  // namespace
}  // namespace edgegrasp::int8::kernels

namespace edgegrasp::int8 {
namespace {

model::ModelFile load(const std::string& path) {
  Result<model::ModelFile> r = model::load_model(test_support::read_file(path));
  if (!r) throw std::runtime_error(path + " refused: " + r.error().describe());
  return std::move(r).value();
}

std::vector<std::uint8_t> test_rgb(std::int32_t h, std::int32_t w, std::uint32_t seed) {
  test::Rng r(seed);
  std::vector<std::uint8_t> rgb(static_cast<std::size_t>(h) * static_cast<std::size_t>(w) * 3);
  for (auto& v : rgb) v = static_cast<std::uint8_t>(r() & 0xFFu);
  return rgb;
}

// Given the golden models (three residual layers of conv, conv, ADD each), when a runner fuses
// and one does not, then the fused one runs 3 fused steps and both give the same latent on every
// Isa, one thread and two (every op split), for sizes that are and are not multiples of 8.
TEST(FusedConvAdd, GraphRunnerFusedAndUnfused_SameLatent) {
  for (const char* path : {"random_model.egm", "trained/encoder_0.egm"}) {
    SCOPED_TRACE(path);
    const model::ModelFile m = load(test_support::golden_dir() + path);
    for (const kernels::Isa isa : kernels::supported_isas()) {
      SCOPED_TRACE(std::string(kernels::isa_name(isa)));
      for (const std::uint32_t threads : {1u, 2u}) {
        for (const auto& [h, w] : {std::pair{29, 37}, std::pair{48, 64}}) {
          const model::RunnerOptions fused{
              .threads = threads, .min_split_work = 0, .measured_fallback = false};
          model::RunnerOptions unfused = fused;
          unfused.fuse_conv_add = false;
          auto a = model::GraphRunner::create(m, h, w, isa, fused);
          auto b = model::GraphRunner::create(m, h, w, isa, unfused);
          ASSERT_TRUE(a) << a.error().describe();
          ASSERT_TRUE(b) << b.error().describe();
          EXPECT_EQ(a->fused_ops(), 3u);
          EXPECT_EQ(b->fused_ops(), 0u);
          EXPECT_LE(a->arena_bytes(), b->arena_bytes());  // the conv tensor gets no block
          for (std::uint32_t frame = 0; frame < 2; ++frame) {
            const auto rgb = test_rgb(h, w, 7 + frame);
            const auto la = a->run(rgb);
            ASSERT_TRUE(la);
            const std::vector<std::int8_t> got(la->begin(), la->end());
            const auto lb = b->run(rgb);
            ASSERT_TRUE(lb);
            const std::vector<std::int8_t> want(lb->begin(), lb->end());
            ASSERT_EQ(got, want) << threads << " threads, " << h << "x" << w;
          }
        }
      }
    }
  }
}

// A hand-built graph: t0 (the image) → conv → t1 → conv → t2; t3 = ADD(t2, t1) or ADD(t1, t2);
// the latent conv t3 → t6 last; variants below. Random weights, 3×3 convs, 24 channels.
model::ConvOp graph_conv(test::Rng& r, std::uint32_t in, std::uint32_t out, std::int32_t in_ch,
                         std::int32_t out_ch, std::int32_t in_zp, std::int32_t out_zp) {
  model::ConvOp c;
  c.in_tensor = in;
  c.out_tensor = out;
  c.params.in_ch = in_ch;
  c.params.out_ch = out_ch;
  c.params.k_h = c.params.k_w = 3;
  c.params.pad_top = c.params.pad_bottom = c.params.pad_left = c.params.pad_right = 1;
  c.params.in_zp = in_zp;
  c.params.out_zp = out_zp;
  c.weights.resize(static_cast<std::size_t>(out_ch * 9 * in_ch));
  for (auto& w : c.weights) w = static_cast<std::int8_t>(r.range(-127, 127));
  for (std::int32_t oc = 0; oc < out_ch; ++oc) {
    c.bias.push_back(r.range(-5000, 5000));
    c.multiplier.push_back(test::random_multiplier(r));
    c.shift.push_back(r.range(-12, -7));
  }
  c.neg_multiplier = c.multiplier;
  c.neg_shift = c.shift;
  return c;
}

struct Graph {
  model::ModelFile m;
  std::uint32_t expected_fused;
};

// conv_first: the conv's output is the ADD's x1; extra_reader: t2 is also read by a later conv
// (then it must stay a tensor: no fusion); add_later: a conv runs between the conv and its ADD.
Graph residual_graph(std::uint32_t seed, bool conv_first, bool extra_reader, bool add_later) {
  test::Rng r(seed);
  Graph g;
  model::ModelFile& m = g.m;
  m.downsample = 1;
  m.pad_rule = model::PadRule::kNone;
  m.tensors.resize(7);
  const std::int32_t zp[7] = {-128, 3, -7, 11, 0, -2, 0};
  for (std::uint32_t t = 0; t < 7; ++t) m.tensors[t].zero_point = zp[t];
  m.ops.emplace_back(graph_conv(r, 0, 1, 3, 24, zp[0], zp[1]));
  m.ops.emplace_back(graph_conv(r, 1, 2, 24, 24, zp[1], zp[2]));
  if (add_later) m.ops.emplace_back(graph_conv(r, 1, 5, 24, 24, zp[1], zp[5]));
  model::AddOp add;
  add.in1_tensor = conv_first ? 2 : 1;
  add.in2_tensor = conv_first ? 1 : 2;
  add.out_tensor = 3;
  add.params = kernels::AddParams{zp[add.in1_tensor],
                                  zp[add.in2_tensor],
                                  zp[3],
                                  test::random_multiplier(r),
                                  -1,
                                  test::random_multiplier(r),
                                  -2,
                                  {1 << 30, -18, 1 << 30, -18}};
  m.ops.emplace_back(add);
  if (extra_reader) m.ops.emplace_back(graph_conv(r, 2, 5, 24, 24, zp[2], zp[5]));
  model::ConvOp latent = graph_conv(r, 3, 6, 24, 8, zp[3], 0);
  m.ops.emplace_back(latent);
  g.expected_fused = extra_reader || add_later ? 0 : 1;
  return g;
}

// Given hand-built residual graphs, the runner fuses exactly when the conv's output is read by
// the next op, an ADD, alone (either ADD input), and fused and unfused runners agree on every Isa.
TEST(FusedConvAdd, HandBuiltGraphs_FuseOnlyASoleNextAddReader) {
  std::uint32_t seed = 40;
  for (const bool conv_first : {true, false}) {
    for (const bool extra_reader : {false, true}) {
      for (const bool add_later : {false, true}) {
        SCOPED_TRACE(std::string(conv_first ? "conv=x1" : "conv=x2") +
                     (extra_reader ? ", t2 read again" : "") +
                     (add_later ? ", a conv between" : ""));
        const Graph g = residual_graph(seed++, conv_first, extra_reader, add_later);
        for (const kernels::Isa isa : kernels::supported_isas()) {
          auto a = model::GraphRunner::create(g.m, 11, 21, isa, {});
          auto b = model::GraphRunner::create(g.m, 11, 21, isa, {.fuse_conv_add = false});
          ASSERT_TRUE(a) << a.error().describe();
          ASSERT_TRUE(b) << b.error().describe();
          EXPECT_EQ(a->fused_ops(), g.expected_fused) << kernels::isa_name(isa);
          const auto rgb = test_rgb(11, 21, seed);
          const auto la = a->run(rgb);
          ASSERT_TRUE(la);
          const std::vector<std::int8_t> got(la->begin(), la->end());
          const auto lb = b->run(rgb);
          ASSERT_TRUE(lb);
          EXPECT_EQ(got, std::vector<std::int8_t>(lb->begin(), lb->end()))
              << kernels::isa_name(isa);
          EXPECT_NE(std::count(got.begin(), got.end(), got.front()),
                    static_cast<std::ptrdiff_t>(got.size()))
              << "a constant latent would compare equal by accident";
        }
      }
    }
  }
}

// Given kKeepAll (every tensor must show after a run), the runner fuses nothing.
TEST(FusedConvAdd, KeepAllPlan_FusesNothing) {
  const model::ModelFile m = load(test_support::golden_dir() + "random_model.egm");
  auto r = model::GraphRunner::create(m, 29, 37, kernels::best_isa(),
                                      {.plan = model::ArenaPlan::kKeepAll});
  ASSERT_TRUE(r) << r.error().describe();
  EXPECT_EQ(r->fused_ops(), 0u);
}

}  // namespace
}  // namespace edgegrasp::int8
