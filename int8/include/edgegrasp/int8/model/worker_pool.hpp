#pragma once
// A fixed team of worker threads made once (at GraphRunner creation) and reused for every frame:
// run() wakes them, each runs the same job with its own index, and run() returns when all are
// done. The calling thread is worker 0, so a pool of size n starts n − 1 threads. Nothing is
// allocated and no thread is created after the constructor.
//
// Waiting spins first, then sleeps: a frame has one barrier per shared op, tens of microseconds
// apart, and a futex sleep/wake costs 5–50 µs, as much as a small conv's share of work; a worker
// that misses the short spin window yields, then sleeps (std::atomic::wait), so an idle pool
// takes no CPU.

#include <atomic>
#include <cstdint>
#include <thread>
#include <vector>

namespace edgegrasp::int8::model {

class WorkerPool {
 public:
  // The job every worker runs: job(ctx, worker index in [0, size())).
  using Job = void (*)(void* ctx, std::uint32_t worker) noexcept;

  explicit WorkerPool(std::uint32_t size);  // size ≥ 1
  ~WorkerPool();
  WorkerPool(const WorkerPool&) = delete;
  WorkerPool& operator=(const WorkerPool&) = delete;

  std::uint32_t size() const noexcept { return size_; }

  // Runs job on every worker and waits for all. One run at a time (not reentrant).
  void run(Job job, void* ctx) noexcept;

  // Inside a job only: returns once every worker has called it the same number of times, so
  // all writes before it (any worker) are visible to all reads after it (release/acquire on the
  // barrier's counters). Every worker must make the same sequence of sync() calls.
  void sync() noexcept;

 private:
  void worker_loop(std::uint32_t index) noexcept;

  std::uint32_t size_;
  // Each on its own cache line: workers spin on them.
  alignas(64) std::atomic<std::uint32_t> generation_{0};  // bumped per run() and at stop
  alignas(64) std::atomic<std::uint32_t> arrived_{0};     // workers at the current barrier
  alignas(64) std::atomic<std::uint32_t> phase_{0};       // bumped when a barrier opens
  // Written by run() (and the destructor) before generation_ is bumped, read after a worker sees
  // the bump: ordered by generation_'s release/acquire.
  Job job_ = nullptr;
  void* ctx_ = nullptr;
  bool stop_ = false;
  std::vector<std::thread> threads_;
};

}  // namespace edgegrasp::int8::model
