#pragma once
// Dynamic batcher with "latest frame wins" per key (one key = one robot connection).
//
// Workers take up to `max_batch` jobs. A worker waits for a fuller batch only while more robots
// are active than jobs are queued, and never longer than `max_delay` after the oldest queued
// job arrived: with one active robot every frame runs at once as a batch of 1.
// A job submitted while an older job of the same key still waits replaces it in place (keeping
// its queue position, so a fast robot does not lose its turn) and the older job goes to
// `on_dropped`. Jobs already taken by a worker are never dropped.
// Staleness: a job that has waited longer than `max_queue` when a worker reaches it is not run;
// it goes to `on_expired` (an overloaded server answers fresh frames, not a growing backlog).
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <map>
#include <mutex>
#include <optional>
#include <thread>
#include <vector>

namespace edgegrasp::server::batch {

struct BatcherOptions {
  std::size_t max_batch = 8;
  std::chrono::microseconds max_delay{4000};
  std::size_t workers = 1;
  // A key counts as active for this long after its last submission.
  std::chrono::milliseconds active_window{1000};
  // Longest wait in the queue before a job expires unrun (0: no deadline).
  std::chrono::milliseconds max_queue{0};
};

template <class Job>
class DynamicBatcher {
 public:
  using Clock = std::chrono::steady_clock;
  using RunBatch = std::function<void(std::vector<Job>& batch)>;
  using Dropped = std::function<void(Job&& job)>;

  // `expired` (optional, default: `dropped`) receives the jobs that outlived `max_queue`.
  DynamicBatcher(BatcherOptions options, RunBatch run, Dropped dropped, Dropped expired = {})
      : options_(options),
        run_(std::move(run)),
        dropped_(std::move(dropped)),
        expired_(expired ? std::move(expired) : dropped_) {
    if (options_.max_batch == 0) options_.max_batch = 1;
    for (std::size_t i = 0; i < std::max<std::size_t>(1, options_.workers); ++i) {
      workers_.emplace_back([this] { work(); });
    }
  }
  ~DynamicBatcher() { stop(); }
  DynamicBatcher(const DynamicBatcher&) = delete;
  DynamicBatcher& operator=(const DynamicBatcher&) = delete;

  // Thread-safe. After stop() a job is handed to `on_dropped` at once.
  void submit(std::uint64_t key, Job job) {
    std::optional<Job> superseded;
    {
      const std::lock_guard lock(mutex_);
      if (stopping_) {
        superseded.emplace(std::move(job));
      } else {
        const auto now = Clock::now();
        last_seen_[key] = now;
        bool replaced = false;
        for (auto& entry : queue_) {
          if (entry.key == key) {
            superseded.emplace(std::move(entry.job));
            entry.job = std::move(job);
            entry.submitted = now;  // the queue position stays, the staleness clock restarts
            replaced = true;
            break;
          }
        }
        if (!replaced) queue_.push_back(Entry{key, std::move(job), now, now});
      }
    }
    wake_.notify_one();
    if (superseded) dropped_(std::move(*superseded));
  }

  // Runs every queued job, then joins the workers. Idempotent.
  void stop() {
    {
      const std::lock_guard lock(mutex_);
      if (stopping_ && workers_.empty()) return;
      stopping_ = true;
    }
    wake_.notify_all();
    for (auto& w : workers_) w.join();
    workers_.clear();
  }

  [[nodiscard]] std::size_t queued() const {
    const std::lock_guard lock(mutex_);
    return queue_.size();
  }

 private:
  struct Entry {
    std::uint64_t key;
    Job job;
    Clock::time_point arrived;    // first job of this queue position (the batching delay)
    Clock::time_point submitted;  // the job now held (the staleness deadline)
  };

  // Keys seen within the active window (prunes the rest). Caller holds the lock.
  std::size_t active_keys(Clock::time_point now) {
    for (auto it = last_seen_.begin(); it != last_seen_.end();) {
      it = (now - it->second > options_.active_window) ? last_seen_.erase(it) : std::next(it);
    }
    return last_seen_.size();
  }

  void work() {
    std::vector<Job> batch;
    std::vector<Job> expired;
    for (;;) {
      {
        std::unique_lock lock(mutex_);
        wake_.wait(lock, [this] { return stopping_ || !queue_.empty(); });
        if (queue_.empty()) return;  // stopping and drained
        // Wait for more only while other active robots may still send within the delay.
        const auto target = std::min(options_.max_batch, active_keys(Clock::now()));
        const auto deadline = queue_.front().arrived + options_.max_delay;
        wake_.wait_until(lock, deadline, [this, target] {
          return stopping_ || queue_.empty() || queue_.size() >= target;
        });
        if (queue_.empty()) continue;  // another worker took them
        const auto now = Clock::now();
        batch.clear();
        while (!queue_.empty() && batch.size() < options_.max_batch) {
          auto& front = queue_.front();
          const bool stale =
              options_.max_queue.count() > 0 && now - front.submitted > options_.max_queue;
          (stale ? expired : batch).push_back(std::move(front.job));
          queue_.pop_front();
        }
      }
      for (auto& job : expired) expired_(std::move(job));
      expired.clear();
      if (batch.empty()) continue;
      run_(batch);
      // Release the jobs now, not when the next batch forms: a job may own its session (the
      // completion handler holds it), and a session kept alive never reports itself closed.
      batch.clear();
    }
  }

  BatcherOptions options_;
  RunBatch run_;
  Dropped dropped_;
  Dropped expired_;
  mutable std::mutex mutex_;
  std::condition_variable wake_;
  std::deque<Entry> queue_;
  std::map<std::uint64_t, Clock::time_point> last_seen_;
  bool stopping_ = false;
  std::vector<std::thread> workers_;
};

}  // namespace edgegrasp::server::batch
