// The multi-threaded graph runner: every thread count gives the one-thread output bit for bit, on
// every Isa, for random-weight, trained and tiny models, at sizes where some workers get no rows,
// with every op split and with the default split (small ops on worker 0 alone). Also the worker
// pool's contract (each worker once per run; sync() orders writes before reads).
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <random>
#include <string>
#include <vector>

#include "edgegrasp/int8/model/graph_runner.hpp"
#include "edgegrasp/int8/model/model_loader.hpp"
#include "edgegrasp/int8/model/worker_pool.hpp"
#include "edgegrasp/test_support/golden_files.hpp"

namespace edgegrasp::int8 {
namespace {

model::ModelFile load(const std::string& path) {
  Result<model::ModelFile> r = model::load_model(test_support::read_file(path));
  if (!r) throw std::runtime_error(path + " refused: " + r.error().describe());
  return std::move(r).value();
}

std::vector<std::uint8_t> random_rgb(std::int32_t h, std::int32_t w, std::uint32_t seed) {
  std::mt19937 gen(seed);
  std::uniform_int_distribution<int> d(0, 255);
  std::vector<std::uint8_t> rgb(static_cast<std::size_t>(h) * static_cast<std::size_t>(w) * 3);
  for (auto& v : rgb) v = static_cast<std::uint8_t>(d(gen));
  return rgb;
}

struct Size {
  std::int32_t h, w;
};

// Given a model, when the same random frames go through runners of 1, 2, 3, 4 and 5 threads
// (kKeepAll; every op split, or the default split), then every tensor of every frame is
// identical to the one-thread runner's.
void expect_threads_match_one_thread(const model::ModelFile& m, const std::vector<Size>& sizes) {
  std::uint32_t seed = 1;
  const auto keep_all = model::ArenaPlan::kKeepAll;
  for (const Size s : sizes) {
    for (const kernels::Isa isa : kernels::supported_isas()) {
      SCOPED_TRACE(std::to_string(s.h) + "x" + std::to_string(s.w) + " " +
                   std::string(kernels::isa_name(isa)));
      auto one = model::GraphRunner::create(m, s.h, s.w, isa, {.plan = keep_all, .threads = 1});
      ASSERT_TRUE(one) << one.error().describe();
      EXPECT_EQ(one->threads(), 1u);
      EXPECT_EQ(one->split_ops(), 0u);
      for (const std::uint64_t min_split : {std::uint64_t{0}, model::kDefaultMinSplitWork}) {
        for (const std::uint32_t n : {2u, 3u, 4u, 5u}) {
          SCOPED_TRACE(std::to_string(n) + " threads, split " + std::to_string(min_split));
          auto many = model::GraphRunner::create(m, s.h, s.w, isa,
                                                 {.plan = keep_all,
                                                  .threads = n,
                                                  .min_split_work = min_split,
                                                  .measured_fallback = false});
          ASSERT_TRUE(many) << many.error().describe();
          EXPECT_EQ(many->threads(), n);
          if (min_split == 0) {
            EXPECT_EQ(many->split_ops(), m.ops.size());
          }
          for (int frame = 0; frame < 2; ++frame) {  // the second frame reuses the pool
            const auto rgb = random_rgb(s.h, s.w, seed++);
            ASSERT_TRUE(one->run(rgb));
            ASSERT_TRUE(many->run(rgb));
            for (std::uint32_t t = 0; t < m.tensors.size(); ++t) {
              const auto a = one->tensor(t);
              const auto b = many->tensor(t);
              ASSERT_TRUE(std::equal(a.begin(), a.end(), b.begin(), b.end()))
                  << n << " threads: tensor " << t << " differs";
            }
          }
        }
      }
    }
  }
}

TEST(EncoderThreads, RandomWeightModel_MatchesOneThread) {
  expect_threads_match_one_thread(load(test_support::golden_dir() + "random_model.egm"),
                                  {{8, 8}, {29, 37}, {61, 83}});
}

TEST(EncoderThreads, TrainedModel_MatchesOneThread) {
  expect_threads_match_one_thread(load(test_support::golden_dir() + "trained/encoder_0.egm"),
                                  {{17, 23}, {48, 64}});
}

// Latents of 1×1 and fewer rows than workers: the idle workers still take part in every sync.
TEST(EncoderThreads, TinyModels_MatchOneThread) {
  const std::string seeds = std::string(EDGEGRASP_SOURCE_DIR) + "/tests/data/fuzz_model_loader/";
  for (const char* name : {"small_model.egm", "random_model_c8.egm", "shipped_encoder_c8.egm"}) {
    SCOPED_TRACE(name);
    expect_threads_match_one_thread(load(seeds + name), {{1, 1}, {3, 17}, {16, 16}, {33, 9}});
  }
}

TEST(EncoderThreads, ThreadCountOutsideRange_IsRefused) {
  const model::ModelFile m = load(test_support::golden_dir() + "random_model.egm");
  for (const std::uint32_t n : {0u, model::GraphRunner::kMaxThreads + 1}) {
    const auto r = model::GraphRunner::create(m, 29, 37, kernels::best_isa(), {.threads = n});
    ASSERT_FALSE(r);
    EXPECT_EQ(r.error().code, ErrorCode::kInvalidArgument);
    EXPECT_EQ(r.error().describe(), "arguments: threads " + std::to_string(n) + " outside 1..64");
  }
}

// A moved runner keeps its pool and still matches.
TEST(EncoderThreads, MovedRunner_StillRuns) {
  const model::ModelFile m = load(test_support::golden_dir() + "random_model.egm");
  auto one = model::GraphRunner::create(m, 29, 37, kernels::best_isa());
  auto many =
      model::GraphRunner::create(m, 29, 37, kernels::best_isa(),
                                 {.threads = 3, .min_split_work = 0, .measured_fallback = false});
  ASSERT_TRUE(one && many);
  model::GraphRunner moved = std::move(*many);
  ASSERT_EQ(moved.split_ops(), m.ops.size());
  const auto rgb = random_rgb(29, 37, 99);
  const auto a = one->run(rgb);
  const auto b = moved.run(rgb);
  ASSERT_TRUE(a && b);
  EXPECT_TRUE(std::equal(a->begin(), a->end(), b->begin(), b->end()));
}

// Given the default split, a frame too small for any op to pay for a barrier runs on the
// calling thread alone (no op split); a 320×240 frame on 2 workers shares every op, on 8 all
// but the 1×1 latent conv (4.9 M MACs, 0.6 M per worker).
TEST(EncoderThreads, DefaultSplit_FallsBackToOneThreadForSmallOps) {
  const model::ModelFile m = load(test_support::golden_dir() + "random_model.egm");
  const auto tiny = model::GraphRunner::create(m, 29, 37, kernels::best_isa(), {.threads = 2});
  ASSERT_TRUE(tiny);
  EXPECT_EQ(tiny->threads(), 2u);
  EXPECT_EQ(tiny->split_ops(), 0u);
  const auto two = model::GraphRunner::create(m, 240, 320, kernels::best_isa(), {.threads = 2});
  ASSERT_TRUE(two);
  EXPECT_EQ(two->split_ops(), m.ops.size());
  const auto eight = model::GraphRunner::create(m, 240, 320, kernels::best_isa(), {.threads = 8});
  ASSERT_TRUE(eight);
  EXPECT_EQ(eight->split_ops(), m.ops.size() - 1);
}

// Given 320×240 frames, the workers' views of the one conv scratch are shifted by the padded rows
// neighbours share (2 rows of a 3×3 conv's 42-pixel rows), so each extra worker adds that much to
// the arena, not a scratch of its own.
TEST(EncoderThreads, SharedScratch_GrowsTheArenaByTheSharedRowsPerWorker) {
  const model::ModelFile m = load(test_support::golden_dir() + "random_model.egm");
  std::vector<std::size_t> arena;
  for (const std::uint32_t n : {1u, 2u, 4u}) {
    const auto r = model::GraphRunner::create(m, 240, 320, kernels::best_isa(), {.threads = n});
    ASSERT_TRUE(r);
    arena.push_back(r->arena_bytes());
  }
  const auto one = model::GraphRunner::create(m, 240, 320, kernels::best_isa());
  ASSERT_TRUE(one);
  const std::size_t step = arena[1] - arena[0];
  EXPECT_GT(arena[1], arena[0]);
  EXPECT_EQ(arena[2] - arena[0], 3 * step);
  EXPECT_LT(step, one->scratch_bytes() / 16);
}

// Given the measured fallback, the first 8 frames alternate workers and the calling thread alone
// (frame 0 on the workers), and every frame, in either mode, equals the one-thread output.
TEST(EncoderThreads, MeasuredFallback_TriesBothModes_SameOutput) {
  const model::ModelFile m = load(test_support::golden_dir() + "random_model.egm");
  auto one = model::GraphRunner::create(m, 29, 37, kernels::best_isa());
  auto many = model::GraphRunner::create(m, 29, 37, kernels::best_isa(),
                                         {.threads = 2, .min_split_work = 0});
  ASSERT_TRUE(one && many);
  for (std::uint32_t frame = 0; frame < 12; ++frame) {
    const auto rgb = random_rgb(29, 37, 500 + frame);
    const auto a = one->run(rgb);
    const auto b = many->run(rgb);
    ASSERT_TRUE(a && b);
    EXPECT_TRUE(std::equal(a->begin(), a->end(), b->begin(), b->end())) << "frame " << frame;
    if (frame < 8) {
      EXPECT_EQ(many->ran_on_workers(), frame % 2 == 0) << "frame " << frame;
    }
  }
  EXPECT_FALSE(one->ran_on_workers());
}

struct PoolProbe {
  model::WorkerPool* pool;
  std::vector<std::uint32_t> slot;  // worker w writes slot[w] before sync
  std::vector<std::uint32_t> seen;  // worker w's sum of all slots after sync
  std::atomic<std::uint32_t> calls{0};
  std::uint32_t round = 0;
};

// Given a pool of n, when 500 runs each write a slot, sync() and read every slot, then each
// worker ran exactly once per run and saw every other worker's write of the same run.
TEST(WorkerPool, EveryWorkerRunsOnce_AndSyncPublishesWrites) {
  for (const std::uint32_t n : {1u, 2u, 3u, 4u}) {
    model::WorkerPool pool(n);
    ASSERT_EQ(pool.size(), n);
    PoolProbe probe{&pool, std::vector<std::uint32_t>(n), std::vector<std::uint32_t>(n)};
    for (std::uint32_t round = 1; round <= 500; ++round) {
      probe.round = round;
      pool.run(
          [](void* ctx, std::uint32_t w) noexcept {
            auto* p = static_cast<PoolProbe*>(ctx);
            p->calls.fetch_add(1, std::memory_order_relaxed);
            p->slot[w] = p->round * 10 + w;
            p->pool->sync();
            std::uint32_t sum = 0;
            for (const std::uint32_t v : p->slot) sum += v;
            p->seen[w] = sum;
            p->pool->sync();  // no slot is rewritten before every worker has read it
          },
          &probe);
      std::uint32_t want = 0;
      for (std::uint32_t w = 0; w < n; ++w) want += round * 10 + w;
      for (std::uint32_t w = 0; w < n; ++w) ASSERT_EQ(probe.seen[w], want) << "worker " << w;
    }
    EXPECT_EQ(probe.calls.load(), 500u * n);
  }
}

}  // namespace
}  // namespace edgegrasp::int8
