#pragma once
// The gripper on its own thread: a hal::Gripper whose driver (and an in-process emulator) is
// polled every `period` by a thread of its own, so a long capture, encode or LOCAL detection on
// the loop's thread never starves the CANopen driver's supervision (heartbeat consumer, set-point
// handshake, motion watchdog: it needs a poll at least every heartbeat / 2). Every call into the
// wrapped gripper, the poll included, holds one mutex: the driver itself is single-threaded.
#include <atomic>
#include <chrono>
#include <cstdint>
#include <functional>
#include <mutex>
#include <thread>

#include "edgegrasp/hal/clock.hpp"
#include "edgegrasp/hal/gripper.hpp"

namespace edgegrasp::edge_fw::app {

class GripperRunner final : public hal::Gripper {
 public:
  using Poll = std::function<void(hal::TimePoint)>;
  // `gripper` and `clock` must outlive the runner; `poll` runs the driver one step.
  GripperRunner(hal::Gripper& gripper, Poll poll, const hal::Clock& clock,
                std::chrono::milliseconds period = std::chrono::milliseconds(2));
  ~GripperRunner() override;  // stops the thread (the gripper is left as it is)
  GripperRunner(const GripperRunner&) = delete;
  GripperRunner& operator=(const GripperRunner&) = delete;

  hal::GripperResult open(double width_m, hal::TimePoint observed_at) override;
  hal::GripperResult close(double force_n, hal::TimePoint observed_at) override;
  hal::GripperResult stop() override;
  hal::GripperResult reset_fault() override;
  hal::GripperState state() const override;
  // How many polls ran (tests: the driver is polled while the caller's thread is busy).
  [[nodiscard]] std::uint64_t polls() const { return polls_.load(); }

 private:
  void run();

  hal::Gripper& gripper_;
  Poll poll_;
  const hal::Clock& clock_;
  std::chrono::milliseconds period_;
  mutable std::mutex mutex_;
  std::atomic<bool> quit_{false};
  std::atomic<std::uint64_t> polls_{0};
  std::thread thread_;  // last: started once everything above is set
};

}  // namespace edgegrasp::edge_fw::app
