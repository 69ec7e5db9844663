#include "edgegrasp/int8/model/worker_pool.hpp"

namespace edgegrasp::int8::model {
namespace {

// A spin-loop hint: lets the sibling hyper-thread run and saves power while spinning.
inline void cpu_relax() noexcept {
#if defined(__x86_64__) || defined(__i386__)
  __builtin_ia32_pause();
#elif defined(__aarch64__) || defined(__arm__)
  asm volatile("yield" ::: "memory");
#endif
}

// Returns once `word` differs from `old` (acquire). Spins 256 pauses (≈ 5 µs on x86: the skew
// of a balanced split at a barrier), then yields up to 64 times (free on an idle core, ≈ 1 µs
// each; on a busy one it lets the worker we wait for run), then sleeps in std::atomic::wait
// (futex). Longer spins lost on a shared 2-core host (bench_edge_encoder, 2^11 or 2^13 pauses:
// 2-4x slower than 2^8 there), where the measured fallback then runs one thread anyway.
void wait_while_equal(const std::atomic<std::uint32_t>& word, std::uint32_t old) noexcept {
  constexpr int kSpins = 256, kYields = 64;
  for (int i = 0; i < kSpins; ++i) {
    if (word.load(std::memory_order_acquire) != old) return;
    cpu_relax();
  }
  for (int i = 0; i < kYields; ++i) {
    if (word.load(std::memory_order_acquire) != old) return;
    std::this_thread::yield();
  }
  while (word.load(std::memory_order_acquire) == old) word.wait(old, std::memory_order_acquire);
}

}  // namespace

WorkerPool::WorkerPool(std::uint32_t size) : size_(size < 1 ? 1 : size) {
  threads_.reserve(size_ - 1);
  for (std::uint32_t i = 1; i < size_; ++i) threads_.emplace_back([this, i] { worker_loop(i); });
}

WorkerPool::~WorkerPool() {
  stop_ = true;
  generation_.fetch_add(1, std::memory_order_release);
  generation_.notify_all();
  for (std::thread& t : threads_) t.join();
}

void WorkerPool::sync() noexcept {
  if (size_ == 1) return;
  // The phase is read before arriving: the last arrival bumps it only after every fetch_add.
  const std::uint32_t phase = phase_.load(std::memory_order_acquire);
  if (arrived_.fetch_add(1, std::memory_order_acq_rel) + 1 == size_) {
    // Every arrival's writes are visible here (the fetch_adds form one release sequence); the
    // reset is ordered before the bump, and no worker arrives again before seeing the bump.
    arrived_.store(0, std::memory_order_relaxed);
    phase_.fetch_add(1, std::memory_order_release);
    phase_.notify_all();
    return;
  }
  wait_while_equal(phase_, phase);
}

void WorkerPool::run(Job job, void* ctx) noexcept {
  if (size_ == 1) {
    job(ctx, 0);
    return;
  }
  job_ = job;
  ctx_ = ctx;
  generation_.fetch_add(1, std::memory_order_release);
  generation_.notify_all();
  job(ctx, 0);
  // The last phase: no worker is still inside the job once this returns, so the caller may
  // reuse ctx (and the next run() cannot race a slow worker reading job_).
  sync();
}

void WorkerPool::worker_loop(std::uint32_t index) noexcept {
  std::uint32_t seen = 0;
  for (;;) {
    wait_while_equal(generation_, seen);
    seen = generation_.load(std::memory_order_acquire);
    if (stop_) return;
    job_(ctx_, index);
    sync();
  }
}

}  // namespace edgegrasp::int8::model
