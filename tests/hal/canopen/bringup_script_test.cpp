// The bring-up script against a scripted node on the in-memory bus, with virtual time: exact
// frames in candump form, and the fault each refusal reports.
#include "edgegrasp/hal/canopen/bringup_script.hpp"

#include <gtest/gtest.h>

#include <map>
#include <string>
#include <vector>

#include "edgegrasp/hal/canopen/cia402.hpp"
#include "edgegrasp/hal/canopen/protocol.hpp"
#include "edgegrasp/hal/sim/memory_can_bus.hpp"
#include "edgegrasp/test_support/scripted_sdo_server.hpp"
#include "edgegrasp/test_support/sdo_bus_fixture.hpp"

namespace edgegrasp::hal::canopen {
namespace {

using namespace std::chrono_literals;
using Frames = std::vector<std::string>;
using Status = BringUpScript::Status;

// The first two entries, then fillers up to `entries` (push_back: GCC 12 at -O3 reports a false
// -Wstringop-overflow in resize(n, value) here, which broke the release build).
PdoConfig rpdo1(std::size_t entries = 2) {
  PdoConfig p;
  p.direction = PdoDirection::kReceive;
  p.node = 0x0A;
  p.entries = {{cia402::kControlword, 0, 16}, {cia402::kTargetPosition, 0, 32}};
  while (p.entries.size() < entries) p.entries.push_back({cia402::kControlword, 0, 8});
  return p;
}

PdoConfig tpdo1(std::size_t entries = 2) {
  PdoConfig p;
  p.direction = PdoDirection::kTransmit;
  p.node = 0x0A;
  p.event_timer_ms = 50;
  p.entries = {{cia402::kStatusword, 0, 16}, {cia402::kPositionActual, 0, 32}};
  while (p.entries.size() < entries) p.entries.push_back({cia402::kStatusword, 0, 8});
  return p;
}

// The script of the default GripperConfig for node 0x0A (the driver's bring-up up to NMT start).
const Frames& kScript = test_support::gripper_bringup_frames();

class BringUpScriptTest : public test_support::SdoBusFixture {
 protected:
  GripperConfig config;
  BringUpScript script{tx, sdo, config, rpdo1(), tpdo1()};
  test_support::ScriptedSdoServer server;
  // Values the node returns for uploads, and the indices it aborts (with the code).
  std::map<uint16_t, uint32_t>& od = server.od;
  std::map<uint16_t, uint32_t>& aborts = server.aborts;

  /// Frames the master sent since the last call, answering each SDO request.
  Frames take() {
    Frames out;
    CanFrame f;
    while (node->receive(f) == CanResult::kOk) {
      out.push_back(to_string(f));
      if (f.id == 0x60A) answer(f);
    }
    return out;
  }
  void answer(const CanFrame& req) {
    if (const auto resp = server.answer(req)) {
      ASSERT_EQ(node->send(*resp), CanResult::kOk);
    }
  }
  /// One control loop step as the driver runs it: frames to the SDO client, then step().
  Status step() {
    CanFrame f;
    while (master->receive(f) == CanResult::kOk) sdo.on_frame(f);
    sdo.poll(clock.now());
    return script.step(clock.now());
  }
  /// Runs the script to its end against the node; all frames sent.
  Frames run() {
    Frames all = take();
    for (int i = 0; i < 100 && step() == Status::kRunning; ++i) {
      const Frames got = take();
      all.insert(all.end(), got.begin(), got.end());
    }
    const Frames last = take();
    all.insert(all.end(), last.begin(), last.end());
    return all;
  }
};

// Given a CiA 402 node that accepts everything, when the script runs, then it sends the
// documented sequence frame for frame and ends with NMT start, knowing the position.
TEST_F(BringUpScriptTest, AcceptingNode_ExactFramesThenDone) {
  EXPECT_EQ(script.size(), 21U);
  EXPECT_EQ(script.status(), Status::kIdle);
  EXPECT_EQ(script.begin(clock.now()), Status::kRunning);
  EXPECT_EQ(run(), kScript);
  EXPECT_EQ(script.status(), Status::kDone);
  EXPECT_FALSE(script.fault());
  ASSERT_TRUE(script.position().has_value());
  EXPECT_EQ(*script.position(), 10000);
  EXPECT_EQ(sdo.status(), SdoClient::Status::kIdle) << "the channel is left free";
}

TEST_F(BringUpScriptTest, OneTransferAtATime_WaitsForTheAnswer) {
  script.begin(clock.now());
  CanFrame f;
  ASSERT_EQ(node->receive(f), CanResult::kOk);
  EXPECT_EQ(to_string(f), "60A#4000100000000000");
  clock.advance(50ms);
  EXPECT_EQ(step(), Status::kRunning);
  EXPECT_EQ(node->receive(f), CanResult::kWouldBlock) << "nothing before the answer";
}

// Given a node that is not a CiA 402 drive, then the 0x1000 read is all it gets, and the fault
// names the refusal and asks for the whole bring-up next time.
TEST_F(BringUpScriptTest, WrongDeviceType_OnlyTheReadGoesOut) {
  od[0x1000] = 0x00000191;
  script.begin(clock.now());
  EXPECT_EQ(run(), Frames{"60A#4000100000000000"});
  EXPECT_EQ(script.status(), Status::kFailed);
  EXPECT_EQ(script.fault().error, Error::kWrongDeviceType);
  EXPECT_EQ(script.fault().kind, GripperFault::kConfiguration);
  EXPECT_FALSE(script.fault().quick_stop);
  EXPECT_TRUE(script.fault().needs_bringup);
  EXPECT_EQ(script.refused_value(), 0x00000191U);
  EXPECT_FALSE(script.position().has_value());
}

TEST_F(BringUpScriptTest, ModeNotAccepted_StopsAfterTheCheck) {
  od[0x6061] = 3;
  script.begin(clock.now());
  const Frames f = run();
  ASSERT_EQ(f.size(), 20U);
  EXPECT_EQ(f.back(), "60A#4061600000000000");
  EXPECT_EQ(script.fault().error, Error::kModeNotAccepted);
  EXPECT_TRUE(script.fault().needs_bringup);
  EXPECT_EQ(script.refused_value(), 3U);
}

TEST_F(BringUpScriptTest, SdoAbort_ConfigurationFaultAtThatStep) {
  aborts[0x6081] = kAbortValueRange;
  script.begin(clock.now());
  EXPECT_EQ(run().back(), "60A#2381600050C30000");
  EXPECT_EQ(script.status(), Status::kFailed);
  EXPECT_EQ(script.fault().error, Error::kSdoAbort);
  EXPECT_EQ(script.fault().kind, GripperFault::kConfiguration);
  EXPECT_TRUE(script.fault().needs_bringup);
  EXPECT_EQ(sdo.abort_code(), kAbortValueRange);
}

TEST_F(BringUpScriptTest, SdoTimeout_TimeoutFault) {
  script.begin(clock.now());
  CanFrame f;
  ASSERT_EQ(node->receive(f), CanResult::kOk);  // unanswered
  clock.advance(99ms);
  EXPECT_EQ(step(), Status::kRunning);
  clock.advance(1ms);
  EXPECT_EQ(step(), Status::kFailed);
  EXPECT_EQ(script.fault().error, Error::kSdoTimeout);
  EXPECT_EQ(script.fault().kind, GripperFault::kTimeout);
  EXPECT_TRUE(script.fault().needs_bringup);
}

// Given a script that ran to its end, when it begins again, then it starts over at the 0x1000
// read and forgets the position until it is read again.
TEST_F(BringUpScriptTest, Begin_StartsOverAtTheFirstStep) {
  script.begin(clock.now());
  run();
  ASSERT_EQ(script.status(), Status::kDone);
  od[0x6064] = 2500;
  EXPECT_EQ(script.begin(clock.now()), Status::kRunning);
  EXPECT_FALSE(script.position().has_value());
  EXPECT_EQ(run(), kScript);
  EXPECT_EQ(*script.position(), 2500);
}

TEST_F(BringUpScriptTest, PdosTooLong_FailWithoutSending) {
  BringUpScript long_script{tx, sdo, config, rpdo1(10), tpdo1(10)};
  EXPECT_EQ(long_script.begin(clock.now()), Status::kFailed);
  EXPECT_EQ(long_script.fault().error, Error::kInvalidConfig);
  EXPECT_EQ(take(), Frames{});
}

}  // namespace
}  // namespace edgegrasp::hal::canopen
