#include "edgegrasp/server/batch/dynamic_batcher.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <future>
#include <mutex>
#include <vector>

namespace eb = edgegrasp::server::batch;
using namespace std::chrono_literals;

namespace {

// Records batches; blocks each batch until `gate` opens so tests control when workers are busy.
struct Recorder {
  std::mutex mutex;
  std::vector<std::vector<int>> batches;
  std::vector<int> dropped;
  std::promise<void> gate;
  std::shared_future<void> open = gate.get_future().share();
  std::atomic<int> started{0};
  bool gated = false;

  eb::DynamicBatcher<int>::RunBatch run() {
    return [this](std::vector<int>& batch) {
      ++started;
      if (gated) open.wait();
      const std::lock_guard lock(mutex);
      batches.push_back(batch);
    };
  }
  eb::DynamicBatcher<int>::Dropped drop() {
    return [this](int&& job) {
      const std::lock_guard lock(mutex);
      dropped.push_back(job);
    };
  }
};

}  // namespace

// Given one active robot and a long max delay, a frame runs at once as a batch of 1.
TEST(DynamicBatcher, SingleSource_RunsImmediatelyAsBatchOfOne) {
  Recorder r;
  eb::DynamicBatcher<int> b({8, 10s, 1}, r.run(), r.drop());
  const auto t0 = std::chrono::steady_clock::now();
  b.submit(1, 42);
  while (r.started.load() == 0) std::this_thread::sleep_for(100us);
  EXPECT_LT(std::chrono::steady_clock::now() - t0, 2s);  // far below the 10 s delay
  b.stop();
  ASSERT_EQ(r.batches.size(), 1U);
  EXPECT_EQ(r.batches[0], std::vector<int>{42});
}

// Given a newer frame of the same robot while the older one still waits, the older is dropped
// and the newer takes its place.
TEST(DynamicBatcher, LatestWins_OlderWaitingFrameOfSameKeyDropped) {
  Recorder r;
  r.gated = true;
  eb::DynamicBatcher<int> b({1, 0us, 1}, r.run(), r.drop());
  b.submit(1, 10);  // taken by the worker, which then blocks on the gate
  while (r.started.load() == 0) std::this_thread::sleep_for(100us);
  b.submit(1, 11);  // waits
  b.submit(2, 20);  // another robot: unaffected
  b.submit(1, 12);  // supersedes 11
  EXPECT_EQ(b.queued(), 2U);
  r.gate.set_value();
  b.stop();
  EXPECT_EQ(r.dropped, std::vector<int>{11});
  ASSERT_EQ(r.batches.size(), 3U);
  EXPECT_EQ(r.batches[0], std::vector<int>{10});
  EXPECT_EQ(r.batches[1], std::vector<int>{12});  // kept robot 1's queue position
  EXPECT_EQ(r.batches[2], std::vector<int>{20});
}

// Given 4 active robots, frames arriving within the delay are run together, up to max_batch.
TEST(DynamicBatcher, ManySources_BatchesUpToMaxBatch) {
  Recorder r;
  r.gated = true;
  eb::DynamicBatcher<int> b({3, 2s, 1}, r.run(), r.drop());
  b.submit(9, 0);  // occupy the worker so the next frames queue up together
  while (r.started.load() == 0) std::this_thread::sleep_for(100us);
  for (int k = 1; k <= 4; ++k) b.submit(static_cast<std::uint64_t>(k), k);
  r.gate.set_value();
  b.stop();
  ASSERT_EQ(r.batches.size(), 3U);
  EXPECT_EQ(r.batches[1], (std::vector<int>{1, 2, 3}));
  EXPECT_EQ(r.batches[2], std::vector<int>{4});
  EXPECT_TRUE(r.dropped.empty());
}

// Given 2 active robots, a waiting frame is joined by the other robot's frame arriving within
// max_delay; when the other robot stays silent, the frame runs alone once the delay passes.
TEST(DynamicBatcher, ManySources_WaitsForOtherRobotsWithinMaxDelay) {
  Recorder r;
  eb::DynamicBatcher<int> b({8, 300ms, 1}, r.run(), r.drop());
  b.submit(1, 1);  // only robot 1 active: runs at once
  while (r.started.load() < 1) std::this_thread::sleep_for(100us);
  b.submit(2, 2);  // robots 1 and 2 active: waits for a second frame
  std::this_thread::sleep_for(20ms);
  EXPECT_EQ(r.started.load(), 1);
  b.submit(1, 3);
  while (r.started.load() < 2) std::this_thread::sleep_for(100us);
  b.submit(2, 4);  // robot 1 silent from now on: runs alone once the 300 ms delay passes
  while (r.started.load() < 3) std::this_thread::sleep_for(100us);
  b.stop();
  ASSERT_EQ(r.batches.size(), 3U);
  EXPECT_EQ(r.batches[0], std::vector<int>{1});
  EXPECT_EQ(r.batches[1], (std::vector<int>{2, 3}));
  EXPECT_EQ(r.batches[2], std::vector<int>{4});
}

TEST(DynamicBatcher, Stop_RunsQueuedJobsAndDropsLaterSubmissions) {
  Recorder r;
  r.gated = true;
  eb::DynamicBatcher<int> b({1, 0us, 1}, r.run(), r.drop());
  b.submit(1, 1);
  while (r.started.load() == 0) std::this_thread::sleep_for(100us);
  b.submit(2, 2);
  auto stopper = std::async(std::launch::async, [&] { b.stop(); });
  std::this_thread::sleep_for(20ms);
  r.gate.set_value();
  stopper.get();
  b.submit(3, 3);  // after stop: refused through on_dropped
  ASSERT_EQ(r.batches.size(), 2U);
  EXPECT_EQ(r.batches[1], std::vector<int>{2});
  EXPECT_EQ(r.dropped, std::vector<int>{3});
}

// Given a job that owns a resource (a session, in the server), when its batch has run, then the
// batcher holds no reference to it, even while no further batch comes.
TEST(DynamicBatcher, Run_ReleasesJobsRightAfterTheirBatch) {
  auto owned = std::make_shared<int>(1);
  std::atomic<int> ran{0};
  eb::DynamicBatcher<std::shared_ptr<int>> b(
      {8, 0us, 1}, [&](std::vector<std::shared_ptr<int>>&) { ++ran; },
      [](std::shared_ptr<int>&&) {});
  b.submit(1, owned);
  while (ran.load() == 0) std::this_thread::sleep_for(100us);
  const auto deadline = std::chrono::steady_clock::now() + 5s;
  while (owned.use_count() > 1 && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(100us);
  }
  EXPECT_EQ(owned.use_count(), 1);
}

// Given a worker busy longer than the staleness deadline, the frames that waited past it come
// back expired, unrun; a frame submitted after the worker freed up runs.
TEST(DynamicBatcher, Staleness_JobsWaitingPastMaxQueueExpireUnrun) {
  Recorder r;
  r.gated = true;
  std::mutex m;
  std::vector<int> expired;
  eb::BatcherOptions o{8, 0us, 1};
  o.max_queue = 400ms;
  eb::DynamicBatcher<int> b(o, r.run(), r.drop(), [&](int&& job) {
    const std::lock_guard lock(m);
    expired.push_back(job);
  });
  b.submit(1, 10);  // occupies the worker
  while (r.started.load() == 0) std::this_thread::sleep_for(100us);
  b.submit(2, 20);
  b.submit(3, 30);
  std::this_thread::sleep_for(1000ms);  // both wait past the deadline
  r.gate.set_value();
  while (true) {
    {
      const std::lock_guard lock(m);
      if (expired.size() == 2) break;
    }
    std::this_thread::sleep_for(1ms);
  }
  b.submit(4, 40);
  b.stop();
  EXPECT_EQ(expired, (std::vector<int>{20, 30}));
  ASSERT_EQ(r.batches.size(), 2U);
  EXPECT_EQ(r.batches[0], std::vector<int>{10});
  EXPECT_EQ(r.batches[1], std::vector<int>{40});
  EXPECT_TRUE(r.dropped.empty());
}

// A replacement restarts the staleness clock: latest-wins keeps the queue position of the old
// frame, not its age.
TEST(DynamicBatcher, Staleness_ReplacementIsJudgedByItsOwnAge) {
  Recorder r;
  r.gated = true;
  std::atomic<int> expired{0};
  eb::BatcherOptions o{8, 0us, 1};
  o.max_queue = 400ms;
  eb::DynamicBatcher<int> b(o, r.run(), r.drop(), [&](int&&) { ++expired; });
  b.submit(1, 10);
  while (r.started.load() == 0) std::this_thread::sleep_for(100us);
  b.submit(2, 20);
  std::this_thread::sleep_for(900ms);
  b.submit(2, 21);  // replaces 20 (dropped); fresh
  r.gate.set_value();
  b.stop();
  EXPECT_EQ(expired.load(), 0);
  EXPECT_EQ(r.dropped, std::vector<int>{20});
  ASSERT_EQ(r.batches.size(), 2U);
  EXPECT_EQ(r.batches[1], std::vector<int>{21});
}
