// GripperRunner: the CANopen driver polled on a thread of its own, so a loop thread busy with a
// long encode or LOCAL detection never delays the driver's reaction to the gripper. Real driver,
// real emulator as an independent device (its own thread, like a node on a real bus), the
// in-memory bus (single-threaded, so every use of it holds one mutex) and the steady clock.
#include <gtest/gtest.h>

#include <atomic>
#include <mutex>
#include <optional>
#include <thread>

#include "edgegrasp/edge_fw/app/gripper_runner.hpp"
#include "edgegrasp/hal/canopen/gripper_driver.hpp"
#include "edgegrasp/hal/emulator/gripper_node.hpp"
#include "edgegrasp/hal/sim/memory_can_bus.hpp"

namespace app = edgegrasp::edge_fw::app;
namespace hal = edgegrasp::hal;
using namespace std::chrono_literals;
using SteadyTime = std::chrono::steady_clock::time_point;

namespace {

// The gripper as a device: steps every millisecond on its own thread, injects a drive fault when
// asked, and notes when the driver's quick stop (RPDO1 controlword 0x0002) reaches the bus.
class Device {
 public:
  explicit Device(const hal::canopen::GripperConfig& config) {
    hal::emulator::NodeConfig nc;
    nc.node_id = config.node_id;
    nc.limits = {0, static_cast<std::int32_t>(config.max_width_m * config.counts_per_m)};
    node_ = std::make_unique<hal::emulator::GripperNode>(*node_port_, nc);
    node_->boot(clock.now());
    thread_ = std::thread([this] { run(); });
  }
  ~Device() {
    quit_ = true;
    thread_.join();
  }
  void inject_fault() { inject_ = true; }
  std::optional<std::chrono::milliseconds> quick_stop_after_fault() {
    const std::lock_guard lock(bus);
    if (!fault_at_ || !quick_stop_at_) return std::nullopt;
    return std::chrono::duration_cast<std::chrono::milliseconds>(*quick_stop_at_ - *fault_at_);
  }

  hal::SteadyClock clock;
  std::mutex bus;  // the in-memory bus is single-threaded
  hal::sim::MemoryCanNetwork network{clock};
  std::unique_ptr<hal::CanBus> driver_port = network.attach();

 private:
  void run() {
    while (!quit_) {
      {
        const std::lock_guard lock(bus);
        const auto now = clock.now();
        if (inject_ && !fault_at_) {
          node_->local_write(0x2001, 0, 0x2310, now);  // drive fault: over-current
          fault_at_ = std::chrono::steady_clock::now();
        }
        node_->step(now);
        hal::CanFrame f;
        while (observer_->receive(f) == hal::CanResult::kOk) {
          if (fault_at_ && !quick_stop_at_ && f.id == 0x20A && f.len >= 2 && f.data[0] == 0x02 &&
              f.data[1] == 0x00) {
            quick_stop_at_ = std::chrono::steady_clock::now();
          }
        }
      }
      std::this_thread::sleep_for(1ms);
    }
  }

  std::unique_ptr<hal::CanBus> node_port_ = network.attach();
  std::unique_ptr<hal::CanBus> observer_ = network.attach(4096);
  std::unique_ptr<hal::emulator::GripperNode> node_;
  std::atomic<bool> quit_{false}, inject_{false};
  std::optional<SteadyTime> fault_at_, quick_stop_at_;
  std::thread thread_;
};

template <class Pred>
bool wait_until(Pred pred, std::chrono::milliseconds limit) {
  const auto end = std::chrono::steady_clock::now() + limit;
  while (std::chrono::steady_clock::now() < end) {
    if (pred()) return true;
    std::this_thread::sleep_for(2ms);
  }
  return pred();
}

// The device, the real driver started on it, and a runner polling the driver under the bus lock.
struct Rig {
  hal::canopen::GripperConfig config;
  Device device{config};
  hal::canopen::GripperDriver driver{*device.driver_port, device.clock, config};
  hal::canopen::Error started = driver.start();
  app::GripperRunner runner{driver,
                            [this](hal::TimePoint now) {
                              const std::lock_guard lock(device.bus);
                              driver.poll(now);
                            },
                            device.clock};
  bool enabled() {
    return started == hal::canopen::Error::kNone &&
           wait_until([&] { return runner.state().mode == hal::GripperMode::kIdle; }, 5s);
  }
};

}  // namespace

// Given a gripper run by the runner, when the drive faults while the caller's thread is busy for
// 400 ms, then the quick stop goes out at once (not when the caller is done), the state says
// fault, and polling went on throughout.
TEST(GripperRunner, FaultWhileCallerBusy_QuickStopAtOnce) {
  Rig rig;
  ASSERT_TRUE(rig.enabled());
  auto& device = rig.device;
  auto& runner = rig.runner;
  const auto before = runner.polls();
  device.inject_fault();
  std::this_thread::sleep_for(400ms);  // the loop's thread, encoding or detecting
  EXPECT_GT(runner.polls(), before + 10);
  const auto after = device.quick_stop_after_fault();
  ASSERT_TRUE(after.has_value()) << "no quick stop on the bus";
  EXPECT_LT(after->count(), 150) << "the quick stop waited for the busy caller";
  const auto s = runner.state();
  EXPECT_EQ(s.mode, hal::GripperMode::kFault);
  // The EMCY (0x2310) or the Fault statusword, whichever the driver saw first.
  EXPECT_TRUE(s.fault == hal::GripperFault::kEmergency || s.fault == hal::GripperFault::kDrive);
}

// The contrast that makes the runner necessary: polled only from the caller's thread, the same
// fault during the same 400 ms pause is answered only when the caller polls again.
TEST(GripperRunner, WithoutIt_QuickStopWaitsForTheCaller) {
  hal::canopen::GripperConfig config;
  Device device(config);
  hal::canopen::GripperDriver driver(*device.driver_port, device.clock, config);
  const auto poll = [&] {
    const std::lock_guard lock(device.bus);
    driver.poll(device.clock.now());
  };
  ASSERT_EQ(driver.start(), hal::canopen::Error::kNone);
  ASSERT_TRUE(wait_until(
      [&] {
        poll();
        const std::lock_guard lock(device.bus);
        return driver.state().mode == hal::GripperMode::kIdle;
      },
      5s));
  device.inject_fault();
  std::this_thread::sleep_for(400ms);
  ASSERT_TRUE(wait_until(
      [&] {
        poll();
        return device.quick_stop_after_fault().has_value();
      },
      2s));
  EXPECT_GE(device.quick_stop_after_fault()->count(), 300);
}

// Calls through the runner are serialised with its polls and reach the driver: a move is
// accepted and the jaws get there.
TEST(GripperRunner, OpenThroughTheRunner_Reached) {
  Rig rig;
  ASSERT_TRUE(rig.enabled());
  auto& device = rig.device;
  auto& runner = rig.runner;
  EXPECT_EQ(runner.open(0.04, device.clock.now()), hal::GripperResult::kAccepted);
  EXPECT_TRUE(wait_until(
      [&] {
        const auto s = runner.state();
        return s.mode == hal::GripperMode::kIdle && std::abs(s.width_m - 0.04) < 1e-3;
      },
      5s));
}
