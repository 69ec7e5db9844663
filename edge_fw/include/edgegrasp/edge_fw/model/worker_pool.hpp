#pragma once
// A fixed team of worker threads made once (at Encoder creation) and reused for every frame:
// run() wakes them, each runs the same job with its own index, and run() returns when all are
// done. The calling thread is worker 0, so a pool of size n starts n − 1 threads. Nothing is
// allocated and no thread is created after the constructor.

#include <barrier>
#include <condition_variable>
#include <cstdint>
#include <mutex>
#include <thread>
#include <vector>

namespace edgegrasp::edge_fw::model {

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
  // all writes before it (any worker) are visible to all reads after it (std::barrier's
  // happens-before). Every worker must make the same sequence of sync() calls.
  void sync() noexcept { phase_.arrive_and_wait(); }

 private:
  void worker_loop(std::uint32_t index) noexcept;

  std::uint32_t size_;
  std::mutex mutex_;
  std::condition_variable wake_;
  std::uint64_t generation_ = 0;  // bumped per run(); workers wait for a change (under mutex_)
  bool stop_ = false;
  Job job_ = nullptr;
  void* ctx_ = nullptr;
  std::barrier<> phase_;  // in-job sync() and the end of each run
  std::vector<std::thread> threads_;
};

}  // namespace edgegrasp::edge_fw::model
