#pragma once
// The measured fallback's decision, apart from any clock: whether the next frame runs on the
// worker pool or on the calling thread alone, from the durations of the frames so far. The
// GraphRunner feeds it each frame's wall time; the tests feed it made-up ones.
//
// Frames 0..7 alternate (frame 0 on the workers), so both modes have a mean. Afterwards the
// faster mode runs, and now and then one frame of the slower one (a re-try), so a change of load
// is seen. A re-try costs (slow − fast) once; the gap to the next one is chosen so that this is at
// most 1/32 of the faster mode's time on average: 32 × (slow − fast) / fast frames, at least 32
// (1 thread 1.7× slower: every 32nd frame, 2.2 %) and at most 1024 (a loaded host where the
// workers wait 10× longer for each other's time slices: every 288th frame, where every 32nd would
// add 28 % to the frame time). Ties go to the calling thread.
//
// Each mode's time is a moving average: a frame of the mode being run counts 1/8 (about the last
// 8 frames); a re-try frame counts 1/2, so the slower mode's figure follows a change of load
// within 2 to 3 re-tries although it is sampled rarely. A frame counts as at most twice its mode's
// mean: on a loaded host one frame now and then loses a time slice or more to another process
// (1–10 ms, several frames' worth), and one such frame must not flip the choice; a lasting
// slow-down still does, the mean growing by 1/8 a frame.

#include <cstdint>

namespace edgegrasp::int8::model {

class MeasuredFallback {
 public:
  static constexpr std::uint64_t kTrialFrames = 8;
  static constexpr std::uint64_t kMinRetryGap = 32;
  static constexpr std::uint64_t kMaxRetryGap = 1024;

  // Whether frame number frames() should run on the workers.
  bool next_on_workers() const noexcept;
  // Records that frame number frames() ran on the workers (or alone) and took `ns`.
  void record(bool on_workers, double ns) noexcept;

  // The frames recorded so far.
  std::uint64_t frames() const noexcept { return frames_; }
  // The mean time of a frame on the workers (or alone); 0 before the first such frame.
  double mean_ns(bool on_workers) const noexcept { return mean_ns_[on_workers ? 1 : 0]; }
  // Whether the workers are the faster mode by the means so far (false on a tie).
  bool workers_faster() const noexcept { return mean_ns_[1] < mean_ns_[0]; }
  // The frame number of the next re-try (after the trial frames).
  std::uint64_t next_retry() const noexcept { return next_retry_; }

 private:
  void plan_retry() noexcept;

  double mean_ns_[2] = {0.0, 0.0};  // [0] alone, [1] on the workers
  std::uint64_t frames_ = 0;
  std::uint64_t next_retry_ = kTrialFrames - 1 + kMinRetryGap;
};

}  // namespace edgegrasp::int8::model
