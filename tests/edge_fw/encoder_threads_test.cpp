// The multi-threaded encoder: every thread count gives the one-thread output bit for bit, on
// every Isa, for random-weight, trained and tiny models, at sizes where some workers get no rows.
// Also the worker pool's contract (each worker once per run; sync() orders writes before reads).
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <random>
#include <string>
#include <vector>

#include "edgegrasp/edge_fw/model/encoder.hpp"
#include "edgegrasp/edge_fw/model/model_loader.hpp"
#include "edgegrasp/edge_fw/model/worker_pool.hpp"
#include "golden_files.hpp"

namespace edgegrasp::edge_fw {
namespace {

model::ModelFile load(const std::string& path) {
  model::LoadResult r = model::load_model(test::read_file(path));
  if (!r.model) throw std::runtime_error(path + " refused: " + r.describe());
  return std::move(*r.model);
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

// Given a model, when the same random frames go through encoders of 1, 2, 3 and 5 threads
// (kKeepAll), then every tensor of every frame is identical to the one-thread encoder's.
void expect_threads_match_one_thread(const model::ModelFile& m, const std::vector<Size>& sizes) {
  std::uint32_t seed = 1;
  for (const Size s : sizes) {
    for (const kernels::Isa isa : kernels::supported_isas()) {
      SCOPED_TRACE(std::to_string(s.h) + "x" + std::to_string(s.w) + " " +
                   std::string(kernels::isa_name(isa)));
      std::string err;
      auto one = model::Encoder::create(m, s.h, s.w, isa, &err, model::Encoder::Plan::kKeepAll, 1);
      ASSERT_TRUE(one) << err;
      EXPECT_EQ(one->threads(), 1u);
      for (const std::uint32_t n : {2u, 3u, 5u}) {
        auto many =
            model::Encoder::create(m, s.h, s.w, isa, &err, model::Encoder::Plan::kKeepAll, n);
        ASSERT_TRUE(many) << err;
        EXPECT_EQ(many->threads(), n);
        for (int frame = 0; frame < 2; ++frame) {  // the second frame reuses the pool
          const auto rgb = random_rgb(s.h, s.w, seed++);
          ASSERT_FALSE(one->encode(rgb).empty());
          ASSERT_FALSE(many->encode(rgb).empty());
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

TEST(EncoderThreads, RandomWeightModel_MatchesOneThread) {
  expect_threads_match_one_thread(load(test::golden_dir() + "random_model.egm"),
                                  {{8, 8}, {29, 37}, {61, 83}});
}

TEST(EncoderThreads, TrainedModel_MatchesOneThread) {
  expect_threads_match_one_thread(load(test::golden_dir() + "trained/encoder_0.egm"),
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
  const model::ModelFile m = load(test::golden_dir() + "random_model.egm");
  for (const std::uint32_t n : {0u, model::Encoder::kMaxThreads + 1}) {
    std::string err;
    EXPECT_FALSE(model::Encoder::create(m, 29, 37, kernels::best_isa(), &err,
                                        model::Encoder::Plan::kReuse, n));
    EXPECT_NE(err.find("threads"), std::string::npos) << err;
  }
}

// A moved encoder keeps its pool and still matches.
TEST(EncoderThreads, MovedEncoder_StillEncodes) {
  const model::ModelFile m = load(test::golden_dir() + "random_model.egm");
  std::string err;
  auto one = model::Encoder::create(m, 29, 37, kernels::best_isa(), &err);
  auto many =
      model::Encoder::create(m, 29, 37, kernels::best_isa(), &err, model::Encoder::Plan::kReuse, 3);
  ASSERT_TRUE(one && many) << err;
  model::Encoder moved = std::move(*many);
  const auto rgb = random_rgb(29, 37, 99);
  const auto a = one->encode(rgb);
  const auto b = moved.encode(rgb);
  EXPECT_TRUE(std::equal(a.begin(), a.end(), b.begin(), b.end()));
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
}  // namespace edgegrasp::edge_fw
