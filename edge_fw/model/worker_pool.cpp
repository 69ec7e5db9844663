#include "edgegrasp/edge_fw/model/worker_pool.hpp"

namespace edgegrasp::edge_fw::model {

WorkerPool::WorkerPool(std::uint32_t size)
    : size_(size < 1 ? 1 : size), phase_(static_cast<std::ptrdiff_t>(size_)) {
  threads_.reserve(size_ - 1);
  for (std::uint32_t i = 1; i < size_; ++i) threads_.emplace_back([this, i] { worker_loop(i); });
}

WorkerPool::~WorkerPool() {
  {
    const std::lock_guard lock(mutex_);
    stop_ = true;
    ++generation_;
  }
  wake_.notify_all();
  for (std::thread& t : threads_) t.join();
}

void WorkerPool::run(Job job, void* ctx) noexcept {
  if (size_ == 1) {
    job(ctx, 0);
    return;
  }
  {
    const std::lock_guard lock(mutex_);
    job_ = job;
    ctx_ = ctx;
    ++generation_;
  }
  wake_.notify_all();
  job(ctx, 0);
  // The last phase: no worker is still inside the job once this returns, so the caller may
  // reuse ctx (and the next run() cannot race a slow worker reading job_).
  phase_.arrive_and_wait();
}

void WorkerPool::worker_loop(std::uint32_t index) noexcept {
  std::uint64_t seen = 0;
  for (;;) {
    Job job = nullptr;
    void* ctx = nullptr;
    {
      std::unique_lock lock(mutex_);
      wake_.wait(lock, [&] { return generation_ != seen; });
      seen = generation_;
      if (stop_) return;
      job = job_;
      ctx = ctx_;
    }
    job(ctx, index);
    phase_.arrive_and_wait();
  }
}

}  // namespace edgegrasp::edge_fw::model
