// The emulator as a `cansend`/`candump` user sees it: raw frames in, exact frames out.
#include "edgegrasp/hal/emulator/gripper_node.hpp"

#include <gtest/gtest.h>

#include "edgegrasp/hal/sim/memory_can_bus.hpp"

namespace edgegrasp::hal::emulator {
namespace {

using namespace std::chrono_literals;
using Frames = std::vector<std::string>;

class GripperNodeTest : public ::testing::Test {
 protected:
  VirtualClock clock;
  sim::MemoryCanNetwork net{clock};
  std::unique_ptr<sim::MemoryCanPort> node_port = net.attach();
  std::unique_ptr<sim::MemoryCanPort> user = net.attach();
  GripperNode node{*node_port, NodeConfig{}};

  void SetUp() override {
    node.boot(clock.now());
    EXPECT_EQ(take(), Frames{"70A#00"});
  }
  Frames take() {
    Frames out;
    CanFrame f;
    while (user->receive(f) == CanResult::kOk) out.push_back(to_string(f));
    return out;
  }
  Frames cansend(const char* text) {
    EXPECT_EQ(user->send(*parse_can_frame(text)), CanResult::kOk);
    node.step(clock.now());
    return take();
  }
};

TEST_F(GripperNodeTest, Sdo_AnswersLikeARealNode) {
  EXPECT_EQ(cansend("60A#4000100000000000"), Frames{"58A#4300100092010200"});
  EXPECT_EQ(cansend("60A#4041600000000000"), Frames{"58A#4B41600040020000"});  // switch on disabled
  EXPECT_EQ(cansend("60A#4018100100000000"), Frames{"58A#431810016A0E0000"});
  EXPECT_EQ(cansend("60A#2B17100064000000"), Frames{"58A#6017100000000000"});
  EXPECT_EQ(cansend("60A#4017100000000000"), Frames{"58A#4B17100064000000"});
}

TEST_F(GripperNodeTest, Sdo_AbortCodes) {
  EXPECT_EQ(cansend("60A#4000300000000000"), Frames{"58A#8000300000000206"});  // no object
  EXPECT_EQ(cansend("60A#4018100900000000"), Frames{"58A#8018100911000906"});  // no sub-index
  EXPECT_EQ(cansend("60A#2341600000000000"), Frames{"58A#8041600002000106"});  // read only
  EXPECT_EQ(cansend("60A#4001200000000000"), Frames{"58A#8001200001000106"});  // write only
  EXPECT_EQ(cansend("60A#2340600000000000"), Frames{"58A#8040600010000706"});  // length
  EXPECT_EQ(cansend("60A#2F60600003000000"), Frames{"58A#8060600030000906"});  // mode 3
  EXPECT_EQ(cansend("60A#2172600000000000"), Frames{"58A#8072600001000405"});  // segmented
  EXPECT_EQ(cansend("60A#2F00160000000000"), Frames{"58A#8000160022000008"});  // PDO valid
  EXPECT_EQ(cansend("60A#4041"), Frames{}) << "short frames are ignored";
}

TEST_F(GripperNodeTest, Sdo_InjectedAbort) {
  EXPECT_EQ(cansend("60A#2B04200081600000"), Frames{"58A#6004200000000000"});
  EXPECT_EQ(cansend("60A#2381600010270000"), Frames{"58A#8081600020000008"});
  EXPECT_EQ(cansend("60A#2B04200000000000"), Frames{"58A#6004200000000000"});
  EXPECT_EQ(cansend("60A#2381600010270000"), Frames{"58A#6081600000000000"});
}

TEST_F(GripperNodeTest, Nmt_HeartbeatAndStates) {
  cansend("60A#2B17100064000000");
  clock.advance(100ms);
  node.step(clock.now());
  EXPECT_EQ(take(), Frames{"70A#7F"});
  EXPECT_EQ(cansend("000#010A"), Frames{"18A#4002"}) << "TPDO1 (default mapping 6041) on start";
  clock.advance(100ms);
  node.step(clock.now());
  EXPECT_EQ(take(), Frames{"70A#05"});
  cansend("000#020A");
  EXPECT_EQ(cansend("60A#4000100000000000"), Frames{}) << "no SDO in STOPPED";
  EXPECT_EQ(cansend("000#810A"), Frames{"70A#00"}) << "reset node";
  EXPECT_EQ(cansend("000#0109"), Frames{}) << "other node";
  EXPECT_EQ(cansend("000#0100"), Frames{"18A#4002"}) << "broadcast start";
}

TEST_F(GripperNodeTest, Heartbeat_SilencedByInjection) {
  cansend("60A#2B17100064000000");
  cansend("60A#2F02200001000000");
  for (int i = 0; i < 5; ++i) {
    clock.advance(100ms);
    node.step(clock.now());
  }
  EXPECT_EQ(take(), Frames{});
  EXPECT_EQ(cansend("60A#4000100000000000"), Frames{"58A#4300100092010200"}) << "still alive";
}

TEST_F(GripperNodeTest, DriveFault_EmcyAndFaultStateThenReset) {
  cansend("000#010A");
  EXPECT_EQ(cansend("60A#2B01200010230000"),
            (Frames{"08A#1023010000000000", "58A#6001200000000000"}));
  EXPECT_EQ(node.drive().state(), canopen::cia402::State::kFault);
  EXPECT_EQ(cansend("60A#403F600000000000"), Frames{"58A#4B3F600010230000"});
  // Fault reset through an SDO write of the controlword (rising edge of bit 7).
  const Frames f = cansend("60A#2B40600080000000");
  EXPECT_EQ(f.front(), "58A#6040600000000000");
  EXPECT_EQ(f.at(1), "08A#0000000000000000") << "EMCY error reset";
  EXPECT_EQ(node.drive().state(), canopen::cia402::State::kSwitchOnDisabled);
}

TEST_F(GripperNodeTest, Rpdo_LengthErrorEmcy) {
  cansend("000#010A");
  EXPECT_EQ(cansend("20A#06"), Frames{"08A#1082010000000000"});
}

}  // namespace
}  // namespace edgegrasp::hal::emulator
