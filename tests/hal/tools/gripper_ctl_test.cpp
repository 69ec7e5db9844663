// edgegrasp-gripper-ctl's steps against the emulator on the in-memory bus, in virtual time.
#include "ctl_session.hpp"

#include "ctl_commands.hpp"

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "edgegrasp/hal/emulator/gripper_node.hpp"
#include "edgegrasp/hal/sim/memory_can_bus.hpp"

namespace edgegrasp::hal::tools {
namespace {

using namespace std::chrono_literals;

class GripperCtlTest : public ::testing::Test {
 protected:
  VirtualClock clock;
  sim::MemoryCanNetwork net{clock};
  std::unique_ptr<sim::MemoryCanPort> master_port = net.attach(1024);
  std::unique_ptr<sim::MemoryCanPort> node_port = net.attach(1024);
  std::unique_ptr<sim::MemoryCanPort> injector = net.attach(1024);
  emulator::GripperNode node{*node_port, emulator::NodeConfig{}};
  canopen::GripperDriver driver{*master_port, clock, canopen::GripperConfig{}};
  std::vector<std::string> lines;
  std::unique_ptr<CtlSession> session;

  void SetUp() override {
    node.boot(clock.now());
    CtlIo io;
    io.idle = [this] {
      clock.advance(5ms);
      node.step(clock.now());
    };
    io.print = [this](const std::string& line) { lines.push_back(line); };
    session = std::make_unique<CtlSession>(driver, *injector, clock, io);
  }
  bool printed(const std::string& part) const {
    for (const auto& l : lines)
      if (l.find(part) != std::string::npos) return true;
    return false;
  }
};

TEST_F(GripperCtlTest, Up_ReachesIdleThenMoves) {
  ASSERT_TRUE(session->run("up"));
  EXPECT_TRUE(session->run("open:0.030"));
  EXPECT_TRUE(session->run("wait:idle:3"));
  EXPECT_TRUE(session->run("expect-width:0.030"));
}

// Given a node whose 0x1000 names CiA 401, when `up` runs, then it fails as soon as the driver
// refused the node (not after the 5 s wait) and the report names the value read.
TEST_F(GripperCtlTest, Up_WrongDeviceFailsAtOnceNamingTheValue) {
  node.od().set(0x1000, 0, 0x0000'0191);
  const TimePoint t0 = clock.now();
  EXPECT_FALSE(session->run("up"));
  EXPECT_LT(clock.now() - t0, 100ms);
  EXPECT_TRUE(printed("error=wrong-device-type (0x1000 = 0x00000191 (profile 401, expected 402))"))
      << (lines.empty() ? "" : lines.back());
  EXPECT_TRUE(session->run("expect-error:wrong-device-type"));
}

TEST_F(GripperCtlTest, Wait_ForAModeEndsAtAFault) {
  ASSERT_TRUE(session->run("up"));
  ASSERT_TRUE(session->run("inject:60A#2B01200010230000"));
  const TimePoint t0 = clock.now();
  EXPECT_FALSE(session->run("wait:holding:5"));
  EXPECT_LT(clock.now() - t0, 100ms);
  EXPECT_TRUE(session->run("wait:fault:1")) << "a wait for the fault itself succeeds";
  EXPECT_TRUE(session->run("expect-fault:emergency"));
}

// The generic commands on the same bus: frames in candump -L form, then the result line.
class CtlCommandTest : public GripperCtlTest {
 protected:
  std::vector<std::string> command(const std::vector<std::string>& args, int want_status = 0) {
    lines.clear();
    CommandIo io;
    io.bus = injector.get();
    io.clock = &clock;
    io.iface = "vcan0";
    io.idle = [this] {
      clock.advance(1ms);
      node.step(clock.now());
    };
    io.print = [this](const std::string& line) { lines.push_back(line); };
    EXPECT_TRUE(is_command(args));
    EXPECT_EQ(run_command(args, io), want_status);
    return lines;
  }
  using Lines = std::vector<std::string>;
};

TEST_F(CtlCommandTest, SdoRead_FramesAndValue) {
  EXPECT_EQ(command({"sdo", "read", "10", "1000:0"}),
            (Lines{"(0.000000) vcan0 60A#4000100000000000", "(0.001000) vcan0 58A#4300100092010200",
                   "sdo: node 10 0x1000:00 = 0x00020192 = 131474 (4 bytes)"}));
  EXPECT_EQ(command({"sdo", "read", "10", "0x1018:1", "u32"}).back(),
            "sdo: node 10 0x1018:01 = 0x00000E6A = 3690 (u32)");
}

TEST_F(CtlCommandTest, SdoRead_StringsExpeditedAndSegmented) {
  const Lines name = command({"sdo", "read", "10", "1008:0"});
  EXPECT_EQ(name.size(), 9U) << "initiate + 3 segments, each request and answer";
  EXPECT_EQ(name.back(), "sdo: node 10 0x1008:00 = \"edgegrasp-gripper\" (17 bytes)");
  EXPECT_EQ(command({"sdo", "read", "10", "100A:0", "str"}).back(),
            "sdo: node 10 0x100A:00 = \"1.0\" (3 bytes)");
}

TEST_F(CtlCommandTest, SdoWriteThenReadSigned) {
  EXPECT_EQ(command({"sdo", "write", "10", "607A:0", "i32", "-5000"}),
            (Lines{"(0.000000) vcan0 60A#237A600078ECFFFF", "(0.001000) vcan0 58A#607A600000000000",
                   "sdo: node 10 0x607A:00 written"}));
  EXPECT_EQ(command({"sdo", "read", "10", "607A:0", "i32"}).back(),
            "sdo: node 10 0x607A:00 = -5000 (0xFFFFEC78, i32)");
}

TEST_F(CtlCommandTest, SdoAbort_ReportedWithCodeAndIndex) {
  EXPECT_EQ(command({"sdo", "read", "10", "3000:0"}, 1).back(),
            "sdo: node 10 0x3000:00 aborted 0x06020000 (object does not exist in the object "
            "dictionary) naming 0x3000:00");
  EXPECT_EQ(command({"sdo", "read", "11", "1000:0"}, 1).back(),
            "sdo: node 11 0x1000:00 sdo-timeout");
  EXPECT_EQ(command({"sdo", "write", "10", "6060:0", "i8", "300"}, 2).size(), 1U) << "no frame";
  EXPECT_EQ(command({"sdo", "read", "10", "zz"}, 2).back(),
            "usage: see the header of hal/tools/ctl_commands.hpp");
}

TEST_F(CtlCommandTest, Nmt_SendsTheCommand) {
  EXPECT_EQ(command({"nmt", "reset-node", "10"}),
            (Lines{"(0.000000) vcan0 000#810A", "nmt: reset-node sent to node 10"}));
  EXPECT_EQ(command({"nmt", "start", "0"}),
            (Lines{"(0.000000) vcan0 000#0100", "nmt: start sent to all nodes"}));
  node.step(clock.now());
  EXPECT_EQ(node.nmt_state(), canopen::NmtState::kOperational);
  EXPECT_EQ(command({"nmt", "bogus", "10"}, 2).size(), 1U);
}

TEST_F(CtlCommandTest, HbWatch_PrintsEachHeartbeat) {
  command({"sdo", "write", "10", "1017:0", "u16", "100"});
  const Lines got = command({"hb", "watch", "10", "0.25"});
  EXPECT_EQ(got, (Lines{"(0.100000) vcan0 70A#7F", "hb: node 10 pre-operational",
                        "(0.200000) vcan0 70A#7F", "hb: node 10 pre-operational",
                        "hb: node 10: 2 heartbeats in 0.250 s"}));
}

TEST_F(CtlCommandTest, Scan_FindsTheEmulator) {
  const Lines got = command({"scan", "50"});
  ASSERT_GE(got.size(), 2U);
  EXPECT_EQ(got[got.size() - 2], "scan: node 10 device type 0x00020192 (profile 402)");
  EXPECT_EQ(got.back(), "scan: 1 node(s) answered within 50 ms");
}

}  // namespace
}  // namespace edgegrasp::hal::tools
