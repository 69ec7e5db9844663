// The measured fallback's decision fed made-up frame times (no clock, no threads): which mode it
// keeps, when it re-tries the other one, how far apart the re-tries are, and how fast it follows
// a change of load.
#include "edgegrasp/int8/model/measured_fallback.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <vector>

namespace edgegrasp::int8::model {
namespace {

// Runs `frames` frames as the fallback decides, each taking alone_ns or workers_ns; returns the
// frame numbers that ran on the workers.
std::vector<std::uint64_t> run_frames(MeasuredFallback& f, std::uint64_t frames, double alone_ns,
                                      double workers_ns) {
  std::vector<std::uint64_t> on_workers;
  for (std::uint64_t i = 0; i < frames; ++i) {
    const std::uint64_t frame = f.frames();
    const bool workers = f.next_on_workers();
    if (workers) on_workers.push_back(frame);
    f.record(workers, workers ? workers_ns : alone_ns);
  }
  return on_workers;
}

// The frames in [begin, end) not in `frames`.
std::vector<std::uint64_t> complement(const std::vector<std::uint64_t>& frames, std::uint64_t begin,
                                      std::uint64_t end) {
  std::vector<std::uint64_t> out;
  std::size_t j = 0;
  for (std::uint64_t i = begin; i < end; ++i) {
    while (j < frames.size() && frames[j] < i) ++j;
    if (j == frames.size() || frames[j] != i) out.push_back(i);
  }
  return out;
}

TEST(MeasuredFallback, TrialFrames_AlternateStartingOnTheWorkers) {
  MeasuredFallback f;
  const auto workers = run_frames(f, 8, 1e6, 1e6);
  EXPECT_EQ(workers, (std::vector<std::uint64_t>{0, 2, 4, 6}));
  EXPECT_EQ(f.frames(), 8u);
  EXPECT_DOUBLE_EQ(f.mean_ns(false), 1e6);
  EXPECT_DOUBLE_EQ(f.mean_ns(true), 1e6);
}

// Given 2 threads 1.25× slower than one, then it keeps one thread and re-tries the workers on
// every 32nd frame (frame 39, 71, ...), the shortest gap, since a re-try costs only 0.25×.
TEST(MeasuredFallback, WorkersSlower_KeepsOneThread_RetriesEvery32ndFrame) {
  MeasuredFallback f;
  run_frames(f, 8, 1.0e6, 1.25e6);
  EXPECT_FALSE(f.workers_faster());
  const auto workers = run_frames(f, 320, 1.0e6, 1.25e6);
  std::vector<std::uint64_t> want;
  for (std::uint64_t r = 39; r < 328; r += 32) want.push_back(r);
  EXPECT_EQ(workers, want);
}

// Given 2 threads 1.7× faster than one, then it keeps the workers and runs one frame alone every
// 32nd frame.
TEST(MeasuredFallback, WorkersFaster_KeepsTheWorkers_RetriesAloneEvery32ndFrame) {
  MeasuredFallback f;
  run_frames(f, 8, 1.7e6, 1.0e6);
  EXPECT_TRUE(f.workers_faster());
  const auto workers = run_frames(f, 320, 1.7e6, 1.0e6);
  std::vector<std::uint64_t> want;
  for (std::uint64_t r = 39; r < 328; r += 32) want.push_back(r);
  EXPECT_EQ(complement(workers, 8, 328), want);
}

TEST(MeasuredFallback, Tie_GoesToOneThread) {
  MeasuredFallback f;
  run_frames(f, 8, 1e6, 1e6);
  EXPECT_FALSE(f.workers_faster());
  EXPECT_FALSE(f.next_on_workers());
}

// Given workers 10× slower (a loaded host), then the re-tries are 32 × 9 = 288 frames apart, so
// they cost at most 1/32 of the one-thread time per frame; at 100× slower the gap stops at 1024
// (a change of load is still seen within ~1 s at 1 ms a frame).
TEST(MeasuredFallback, MuchSlowerWorkers_RetryLessOften_CostAtMostOne32nd) {
  for (const double slower : {10.0, 100.0}) {
    SCOPED_TRACE(slower);
    MeasuredFallback f;
    const double alone = 1e6;
    run_frames(f, 8, alone, alone * slower);
    const std::uint64_t gap = slower == 10.0 ? 288 : MeasuredFallback::kMaxRetryGap;
    EXPECT_EQ(f.next_retry(), 7 + gap);
    const std::uint64_t frames = 20000;
    const auto workers = run_frames(f, frames, alone, alone * slower);
    ASSERT_GE(workers.size(), 2u);
    for (std::size_t i = 1; i < workers.size(); ++i) {
      EXPECT_EQ(workers[i] - workers[i - 1], gap) << "re-try " << i;
    }
    const double retry_cost = static_cast<double>(workers.size()) * alone * (slower - 1);
    if (slower == 10.0) {
      EXPECT_LE(retry_cost / static_cast<double>(frames), alone / 32 * 1.01);
    }
  }
}

// Given one thread faster (workers 3×), when the host becomes idle and the workers run 0.6× the
// one-thread time, then a re-try sees it and the workers run from then on (within 3 re-tries:
// the workers' mean moves half way per re-try, 3.0 → 1.8 → 1.2 → 0.9 ms).
TEST(MeasuredFallback, LoadDrops_RetriesSwitchToTheWorkers) {
  MeasuredFallback f;
  run_frames(f, 200, 1.0e6, 3.0e6);
  EXPECT_FALSE(f.workers_faster());
  const std::uint64_t change = f.frames();
  const auto workers = run_frames(f, 400, 1.0e6, 0.6e6);
  ASSERT_FALSE(workers.empty());
  EXPECT_TRUE(f.workers_faster());
  // The first re-try after the change comes within one gap (32 × 2 = 64 frames); the switch
  // after at most 3 re-tries, 64 + 32 + 32 frames.
  EXPECT_LT(workers.front(), change + 64);
  std::uint64_t switched = 0;
  for (std::size_t i = 1; i < workers.size(); ++i) {
    if (workers[i] == workers[i - 1] + 1) {
      switched = workers[i - 1];
      break;
    }
  }
  ASSERT_NE(switched, 0u) << "never ran two frames in a row on the workers";
  EXPECT_LE(switched, change + 64 + 32 + 32);
  // From the switch on, only the re-tries run alone (every 32nd frame: 0.4 / 0.6 × 32 = 22).
  const auto alone = complement(workers, switched, change + 400);
  for (std::size_t i = 1; i < alone.size(); ++i) EXPECT_EQ(alone[i] - alone[i - 1], 32u);
}

// Given the workers faster (1.0 vs 1.7 ms), when the host becomes loaded and they run 5× slower,
// then the moving average (1/8 per frame, each frame at most twice the mean) gives up the workers
// within 5 frames (1.0 → 1.13 → 1.27 → 1.42 → 1.60 → 1.80 ms), without waiting for a re-try.
TEST(MeasuredFallback, LoadRises_FallsBackToOneThreadWithinAFewFrames) {
  MeasuredFallback f;
  run_frames(f, 100, 1.7e6, 1.0e6);
  ASSERT_TRUE(f.workers_faster());
  const std::uint64_t change = f.frames();
  const auto workers = run_frames(f, 100, 1.7e6, 5.0e6);
  EXPECT_FALSE(f.workers_faster());
  ASSERT_FALSE(workers.empty());
  EXPECT_EQ(workers.front(), change);
  std::uint64_t last_run = change;
  while (std::find(workers.begin(), workers.end(), last_run + 1) != workers.end()) ++last_run;
  EXPECT_LE(last_run - change + 1, 5u);
}

// Given the workers faster, when one frame on them is preempted (20 ms instead of 1), then they
// keep running: the frame counts as twice the mean, 1.0 → 1.125 ms, still below 1.7.
TEST(MeasuredFallback, OnePreemptedFrame_DoesNotFlipTheChoice) {
  MeasuredFallback f;
  run_frames(f, 100, 1.7e6, 1.0e6);
  ASSERT_TRUE(f.next_on_workers());
  f.record(true, 20e6);
  EXPECT_DOUBLE_EQ(f.mean_ns(true), 1.125e6);
  EXPECT_TRUE(f.workers_faster());
  EXPECT_TRUE(f.next_on_workers());
}

}  // namespace
}  // namespace edgegrasp::int8::model
