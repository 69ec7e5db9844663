// The real driver against the real emulator on the in-memory bus, in virtual time: the same pair
// the HIL suite runs over vcan, here deterministic and fast.
#include <gtest/gtest.h>

#include <fstream>
#include <string>
#include <vector>

#include "edgegrasp/hal/canopen/gripper_driver.hpp"
#include "edgegrasp/hal/emulator/gripper_node.hpp"
#include "edgegrasp/hal/sim/memory_can_bus.hpp"

namespace edgegrasp::hal {
namespace {

using namespace std::chrono_literals;
using canopen::Error;

class DriverEmulatorTest : public ::testing::Test {
 protected:
  VirtualClock clock;
  sim::MemoryCanNetwork net{clock};
  std::unique_ptr<sim::MemoryCanPort> master_port = net.attach(1024);
  std::unique_ptr<sim::MemoryCanPort> node_port = net.attach(1024);
  std::unique_ptr<sim::MemoryCanPort> user = net.attach(4096);  // a cansend user on the same bus
  emulator::NodeConfig node_config = [] {
    emulator::NodeConfig c;
    c.object_position = 30000;  // a 30 mm object
    return c;
  }();
  emulator::GripperNode node{*node_port, node_config};
  canopen::GripperDriver driver{*master_port, clock, canopen::GripperConfig{}};

  void SetUp() override {
    node.boot(clock.now());
    ASSERT_EQ(driver.start(), Error::kNone);
    ASSERT_TRUE(run_until([&] { return driver.state().mode == GripperMode::kIdle; }, 2s));
  }
  /// Runs the 1 ms loop of both nodes until `done` or `limit` of virtual time.
  template <class Pred>
  bool run_until(Pred done, Duration limit) {
    const TimePoint end = clock.now() + limit;
    while (clock.now() < end) {
      clock.advance(1ms);
      node.step(clock.now());
      driver.poll(clock.now());
      if (done()) return true;
    }
    return false;
  }
  void cansend(const char* text) { ASSERT_EQ(user->send(*parse_can_frame(text)), CanResult::kOk); }
};

// The bring-up as the HIL suite checks it on vcan: NMT, SDO, RPDO frames (ids 000, 60A, 58A, 20A)
// up to enable operation, against the golden file both suites share.
TEST_F(DriverEmulatorTest, BringUp_MatchesGoldenFrames) {
  std::vector<std::string> got;
  for (const CanFrame& f : net.log()) {
    if (f.id == 0x000 || f.id == 0x60A || f.id == 0x58A || f.id == 0x20A)
      got.push_back(to_string(f));
    if (!got.empty() && got.back() == "20A#0F0010270000") break;
  }
  std::ifstream in(std::string(EDGEGRASP_TEST_DATA_DIR) + "/hal_hil/bringup.frames");
  ASSERT_TRUE(in.good()) << "missing tests/data/hal_hil/bringup.frames";
  std::vector<std::string> want;
  for (std::string line; std::getline(in, line);) {
    if (!line.empty() && line[0] != '#') want.push_back(line.substr(0, line.find(' ')));
  }
  std::string dump;
  for (const auto& g : got) dump += g + "\n";
  EXPECT_EQ(got, want) << dump;
}

TEST_F(DriverEmulatorTest, OpenThenCloseOnObject_Holds) {
  ASSERT_EQ(driver.open(0.060, clock.now()), GripperResult::kAccepted);
  const TimePoint t0 = clock.now();
  ASSERT_TRUE(run_until([&] { return driver.state().mode == GripperMode::kIdle; }, 3s));
  // 50000 counts at 50000 counts/s: 1 s of travel, plus TPDO inhibit (10 ms) latencies.
  EXPECT_GE(clock.now() - t0, 1000ms);
  EXPECT_LE(clock.now() - t0, 1050ms);
  EXPECT_NEAR(driver.state().width_m, 0.060, 1e-6);

  ASSERT_EQ(driver.close(40.0, clock.now()), GripperResult::kAccepted);
  ASSERT_TRUE(run_until([&] { return driver.state().mode == GripperMode::kHolding; }, 3s));
  const GripperState s = driver.state();
  EXPECT_TRUE(s.object_held);
  EXPECT_NEAR(s.width_m, 0.030, 1e-6);
  EXPECT_EQ(node.od().get(0x6072), 200U) << "40 N of 200 N rated";

  ASSERT_EQ(driver.open(0.050, clock.now()), GripperResult::kAccepted);
  ASSERT_TRUE(run_until([&] { return driver.state().mode == GripperMode::kIdle; }, 3s));
  EXPECT_FALSE(driver.state().object_held);
}

TEST_F(DriverEmulatorTest, DriveFaultInjected_FaultCodeThenReset) {
  cansend("60A#2B01200010230000");  // inject over-current
  ASSERT_TRUE(run_until([&] { return driver.state().mode == GripperMode::kFault; }, 1s));
  EXPECT_EQ(driver.state().fault, GripperFault::kEmergency);
  EXPECT_EQ(driver.state().fault_code, 0x2310);
  ASSERT_EQ(driver.reset_fault(), GripperResult::kAccepted);
  ASSERT_TRUE(run_until([&] { return driver.state().mode == GripperMode::kIdle; }, 2s));
  ASSERT_EQ(driver.open(0.020, clock.now()), GripperResult::kAccepted);
  ASSERT_TRUE(run_until([&] { return driver.state().mode == GripperMode::kIdle; }, 2s));
  EXPECT_NEAR(driver.state().width_m, 0.020, 1e-6);
}

TEST_F(DriverEmulatorTest, HeartbeatStops_DetectedWithinTwoPeriodsAndRecovered) {
  EXPECT_FALSE(run_until([&] { return driver.state().mode != GripperMode::kIdle; }, 300ms))
      << "steady heartbeats keep the driver idle";
  cansend("60A#2F02200001000000");
  const TimePoint injected = clock.now();
  ASSERT_TRUE(run_until([&] { return driver.state().mode == GripperMode::kFault; }, 1s));
  EXPECT_EQ(driver.last_error(), Error::kHeartbeatLost);
  EXPECT_LE(clock.now() - injected, 200ms + 2ms);
  cansend("60A#2F02200000000000");  // heartbeat back
  run_until([] { return false; }, 10ms);
  ASSERT_EQ(driver.reset_fault(), GripperResult::kAccepted);
  ASSERT_TRUE(run_until([&] { return driver.state().mode == GripperMode::kIdle; }, 2s));
}

TEST_F(DriverEmulatorTest, WatchdogStopsAStalledMotion) {
  cansend("60A#2F81600000000000");  // profile velocity 0 (u8 write: wrong length -> aborted)
  cansend("60A#2381600001000000");  // 1 count/s: the move cannot finish in time
  run_until([] { return false; }, 5ms);
  ASSERT_EQ(driver.open(0.011, clock.now()), GripperResult::kAccepted);  // 1000 counts
  ASSERT_FALSE(run_until([&] { return driver.state().mode == GripperMode::kIdle; }, 1490ms));
  ASSERT_TRUE(run_until([&] { return driver.state().mode == GripperMode::kFault; }, 100ms));
  EXPECT_EQ(driver.last_error(), Error::kMotionTimeout);
  EXPECT_EQ(node.drive().state(), canopen::cia402::State::kSwitchOnDisabled) << "quick-stopped";
}

TEST_F(DriverEmulatorTest, NodeReset_DetectedAndFullBringUpRecovers) {
  cansend("000#810A");
  ASSERT_TRUE(run_until([&] { return driver.state().mode == GripperMode::kFault; }, 500ms));
  EXPECT_EQ(driver.last_error(), Error::kNodeStateChanged);
  ASSERT_EQ(driver.reset_fault(), GripperResult::kAccepted);
  ASSERT_TRUE(run_until([&] { return driver.state().mode == GripperMode::kIdle; }, 2s));
}

}  // namespace
}  // namespace edgegrasp::hal
