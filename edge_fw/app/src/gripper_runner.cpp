#include "edgegrasp/edge_fw/app/gripper_runner.hpp"

namespace edgegrasp::edge_fw::app {

GripperRunner::GripperRunner(hal::Gripper& gripper, Poll poll, const hal::Clock& clock,
                             std::chrono::milliseconds period)
    : gripper_(gripper), poll_(std::move(poll)), clock_(clock), period_(period), thread_([this] {
        run();
      }) {}

GripperRunner::~GripperRunner() {
  quit_ = true;
  thread_.join();
}

void GripperRunner::run() {
  auto next = std::chrono::steady_clock::now();
  while (!quit_.load()) {
    {
      const std::lock_guard lock(mutex_);
      poll_(clock_.now());
    }
    ++polls_;
    next += period_;
    const auto now = std::chrono::steady_clock::now();
    if (next < now) next = now;  // late (a descheduled thread): no burst of catch-up polls
    std::this_thread::sleep_until(next);
  }
}

hal::GripperResult GripperRunner::open(double width_m, hal::TimePoint observed_at) {
  const std::lock_guard lock(mutex_);
  return gripper_.open(width_m, observed_at);
}

hal::GripperResult GripperRunner::close(double force_n, hal::TimePoint observed_at) {
  const std::lock_guard lock(mutex_);
  return gripper_.close(force_n, observed_at);
}

hal::GripperResult GripperRunner::stop() {
  const std::lock_guard lock(mutex_);
  return gripper_.stop();
}

hal::GripperResult GripperRunner::reset_fault() {
  const std::lock_guard lock(mutex_);
  return gripper_.reset_fault();
}

hal::GripperState GripperRunner::state() const {
  const std::lock_guard lock(mutex_);
  return gripper_.state();
}

}  // namespace edgegrasp::edge_fw::app
