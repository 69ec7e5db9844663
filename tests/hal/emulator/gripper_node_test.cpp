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

// Given the default RPDO1 mapping (controlword, 2 bytes), when an RPDO is 1 byte short, then EMCY
// 0x8210 with error register 0x11 (generic + communication), nothing applied, once per error;
// when a correct RPDO follows, it is applied and EMCY 0x0000 clears the register.
TEST_F(GripperNodeTest, Rpdo_TooShortRaises8210UntilACorrectOne) {
  cansend("000#010A");
  take();
  EXPECT_EQ(cansend("20A#06"), Frames{"08A#1082110000000000"});
  EXPECT_EQ(cansend("60A#4001100000000000"), Frames{"58A#4F01100011000000"});
  EXPECT_EQ(cansend("20A#06"), Frames{}) << "the same error again: no second EMCY";
  EXPECT_EQ(node.drive().state(), canopen::cia402::State::kSwitchOnDisabled) << "not applied";
  const Frames f = cansend("20A#0600");
  ASSERT_FALSE(f.empty());
  EXPECT_EQ(f.front(), "08A#0000000000000000") << "error reset";
  EXPECT_EQ(node.drive().state(), canopen::cia402::State::kReadyToSwitchOn) << "applied";
  EXPECT_EQ(cansend("60A#4001100000000000"), Frames{"58A#4F01100000000000"});
}

// Given the default mapping, when an RPDO is longer than mapped, then EMCY 0x8220, not applied.
TEST_F(GripperNodeTest, Rpdo_TooLongRaises8220AndIsNotApplied) {
  cansend("000#010A");
  take();
  EXPECT_EQ(cansend("20A#060000"), Frames{"08A#2082110000000000"});
  EXPECT_EQ(node.drive().state(), canopen::cia402::State::kSwitchOnDisabled) << "not applied";
  EXPECT_EQ(cansend("20A#06"), Frames{"08A#1082110000000000"}) << "another error: its EMCY";
  const Frames f = cansend("20A#0600");
  ASSERT_FALSE(f.empty());
  EXPECT_EQ(f.front(), "08A#0000000000000000");
}

// Given a drive fault (register 0x01) and a PDO length error (0x11), when the PDO error clears,
// then EMCY 0x0000 carries the drive fault's 0x01 still; the fault reset then clears it to 0.
TEST_F(GripperNodeTest, ErrorRegister_TracksEachActiveError) {
  cansend("000#010A");
  take();
  EXPECT_EQ(cansend("60A#2B01200010230000"),
            (Frames{"08A#1023010000000000", "58A#6001200000000000"}));
  EXPECT_EQ(cansend("20A#06"), Frames{"08A#1082110000000000"});
  EXPECT_EQ(cansend("20A#0000"), Frames{"08A#0000010000000000"});
  EXPECT_EQ(cansend("60A#4001100000000000"), Frames{"58A#4F01100001000000"});
  const Frames f = cansend("60A#2B40600080000000");
  EXPECT_EQ(f.at(1), "08A#0000000000000000");
  EXPECT_EQ(cansend("60A#4001100000000000"), Frames{"58A#4F01100000000000"});
}

TEST_F(GripperNodeTest, InjectedEmcy_StaysActiveUntilCleared) {
  EXPECT_EQ(cansend("60A#2B05200030810000"),
            (Frames{"08A#3081110000000000", "58A#6005200000000000"}));
  EXPECT_EQ(cansend("60A#4001100000000000"), Frames{"58A#4F01100011000000"});
  EXPECT_EQ(cansend("60A#2B05200000000000"),
            (Frames{"08A#0000000000000000", "58A#6005200000000000"}));
}

// Given COB-ID EMCY 0x1014 = 0x8A, when it is disabled (bit 31) and moved to 0x0FF, then EMCY
// goes out on 0x0FF once enabled, and the id cannot change while valid.
TEST_F(GripperNodeTest, CobIdEmcy_1014ConfiguresTheProducer) {
  EXPECT_EQ(cansend("60A#4014100000000000"), Frames{"58A#431410008A000000"});
  EXPECT_EQ(cansend("60A#23141000FF000000"), Frames{"58A#8014100030000906"}) << "while valid";
  EXPECT_EQ(cansend("60A#23141000FF000080"), Frames{"58A#6014100000000000"});
  EXPECT_EQ(cansend("60A#2B05200000100000"), Frames{"58A#6005200000000000"}) << "no EMCY";
  EXPECT_EQ(cansend("60A#23141000FF000000"), Frames{"58A#6014100000000000"});
  EXPECT_EQ(cansend("60A#2B05200000000000"),
            (Frames{"0FF#0000000000000000", "58A#6005200000000000"}));
}

// The objects CiA 301 / CiA 402 tools read, with their CiA 301 sizes: expedited for numbers,
// segmented upload for the device name.
TEST_F(GripperNodeTest, Objects_MandatoryAndConditionalAreReadable) {
  EXPECT_EQ(cansend("60A#4001100000000000"), Frames{"58A#4F01100000000000"});  // u8
  EXPECT_EQ(cansend("60A#4014100000000000"), Frames{"58A#431410008A000000"});  // u32
  EXPECT_EQ(cansend("60A#4000120000000000"), Frames{"58A#4F00120002000000"});
  EXPECT_EQ(cansend("60A#4000120100000000"), Frames{"58A#430012010A060000"});
  EXPECT_EQ(cansend("60A#4000120200000000"), Frames{"58A#430012028A050000"});
  EXPECT_EQ(cansend("60A#405A600000000000"), Frames{"58A#4B5A600002000000"});  // i16 = 2
  EXPECT_EQ(cansend("60A#4083600000000000"), Frames{"58A#4383600040420F00"});  // u32
  EXPECT_EQ(cansend("60A#4084600000000000"), Frames{"58A#4384600040420F00"});
  EXPECT_EQ(cansend("60A#4002650000000000"), Frames{"58A#4302650001000000"});  // pp only
  EXPECT_EQ(cansend("60A#400A100000000000"), Frames{"58A#470A1000312E3000"});  // "1.0"
  EXPECT_EQ(cansend("60A#2B5A600005000000"), Frames{"58A#805A600030000906"}) << "not modelled";
  EXPECT_EQ(cansend("60A#2B5A600000000000"), Frames{"58A#605A600000000000"});
  EXPECT_EQ(cansend("60A#2383600000350C00"), Frames{"58A#6083600000000000"});
  EXPECT_EQ(cansend("60A#2302650000000000"), Frames{"58A#8002650002000106"}) << "read only";
}

// Given 0x1008 = "edgegrasp-gripper" (17 bytes), when uploaded, then a segmented upload: initiate
// with size 17, three segments with alternating toggle, the last with c = 1 and n = 4.
TEST_F(GripperNodeTest, Sdo_SegmentedUploadOfDeviceName) {
  EXPECT_EQ(cansend("60A#4008100000000000"), Frames{"58A#4108100011000000"});
  EXPECT_EQ(cansend("60A#6000000000000000"), Frames{"58A#0065646765677261"});  // "edgegra"
  EXPECT_EQ(cansend("60A#7000000000000000"), Frames{"58A#1073702D67726970"});  // "sp-grip"
  EXPECT_EQ(cansend("60A#6000000000000000"), Frames{"58A#0970657200000000"});  // "per", last
  EXPECT_EQ(cansend("60A#7000000000000000"), Frames{"58A#8008100001000405"}) << "none running";
  cansend("60A#4008100000000000");
  EXPECT_EQ(cansend("60A#7000000000000000"), Frames{"58A#8008100000000305"}) << "toggle";
  EXPECT_EQ(cansend("60A#2308100000000000"), Frames{"58A#8008100002000106"}) << "constant";
}

}  // namespace
}  // namespace edgegrasp::hal::emulator
