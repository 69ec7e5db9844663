// Exact frame sequences of the CiA 402 gripper driver against a scripted node on the in-memory
// bus, with virtual time. Frames are compared in candump form ("60A#4000100000000000").
#include "edgegrasp/hal/canopen/gripper_driver.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <string>
#include <vector>

#include "edgegrasp/hal/canopen/protocol.hpp"
#include "edgegrasp/hal/sim/memory_can_bus.hpp"
#include "edgegrasp/test_support/scripted_sdo_server.hpp"
#include "edgegrasp/test_support/sdo_bus_fixture.hpp"

namespace edgegrasp::hal::canopen {
namespace {

using namespace std::chrono_literals;
using Frames = std::vector<std::string>;

class GripperDriverTest : public test_support::CanBusFixture {
 protected:
  GripperConfig config;
  std::unique_ptr<GripperDriver> driver;
  test_support::ScriptedSdoServer server;
  // Values the scripted node returns for SDO uploads, and the indices it aborts (with the code).
  std::map<uint16_t, uint32_t>& od = server.od;
  std::map<uint16_t, uint32_t>& aborts = server.aborts;
  bool auto_sdo = true;

  void SetUp() override {
    od[0x603F] = 0;  // error code: none
    driver = std::make_unique<GripperDriver>(*master, clock, config);
  }

  /// Frames the master sent since the last call.
  Frames take() {
    Frames out;
    CanFrame f;
    while (node->receive(f) == CanResult::kOk) {
      out.push_back(to_string(f));
      if (auto_sdo && f.id == 0x60A) answer_sdo(f);
    }
    return out;
  }
  void answer_sdo(const CanFrame& req) {
    if (auto resp = server.answer(req)) pending_.push_back(*resp);
  }
  void send(const char* text) { ASSERT_EQ(node->send(*parse_can_frame(text)), CanResult::kOk); }
  /// Polls and collects until the master goes quiet (answers SDOs in between).
  Frames exchange() {
    Frames all;
    for (int i = 0; i < 100; ++i) {
      for (const CanFrame& f : pending_) node->send(f);
      pending_.clear();
      driver->poll(clock.now());
      Frames got = take();
      if (got.empty() && pending_.empty()) break;
      all.insert(all.end(), got.begin(), got.end());
    }
    return all;
  }
  void bring_up() {
    ASSERT_EQ(driver->start(), Error::kNone);
    exchange();
    send("18A#400210270000");
    exchange();
    send("18A#210210270000");
    exchange();
    send("18A#230210270000");
    exchange();
    send("18A#270210270000");
    exchange();
    ASSERT_EQ(driver->state().mode, GripperMode::kIdle);
  }

  std::vector<CanFrame> pending_;
};

// Given a CiA 402 node 0x0A that accepts everything, when the driver starts, then it sends the
// documented configuration and enabling sequence, frame for frame.
TEST_F(GripperDriverTest, BringUp_ExactFrameSequence) {
  ASSERT_EQ(driver->start(), Error::kNone);
  EXPECT_EQ(driver->state().mode, GripperMode::kStarting);
  const Frames config_frames = exchange();
  const Frames& expected = test_support::gripper_bringup_frames();
  EXPECT_EQ(config_frames, expected);
  send("18A#400210270000");  // switch on disabled, at 10000 counts
  EXPECT_EQ(exchange(), Frames{"20A#060010270000"});
  send("18A#400210270000");  // a TPDO refresh of the same state is not answered twice
  EXPECT_EQ(exchange(), Frames{});
  send("18A#210210270000");
  EXPECT_EQ(exchange(), Frames{"20A#070010270000"});
  send("18A#230210270000");
  EXPECT_EQ(exchange(), Frames{"20A#0F0010270000"});
  send("18A#270210270000");
  EXPECT_EQ(exchange(), Frames{});
  const GripperState s = driver->state();
  EXPECT_EQ(s.mode, GripperMode::kIdle);
  EXPECT_DOUBLE_EQ(s.width_m, 0.010);
}

TEST_F(GripperDriverTest, Open_ExactFramesWithSetpointHandshake) {
  bring_up();
  ASSERT_EQ(driver->open(0.040, clock.now()), GripperResult::kAccepted);
  EXPECT_EQ(take(), Frames{"20A#3F00409C0000"});  // 40000 counts, new set-point + immediately
  EXPECT_EQ(driver->state().mode, GripperMode::kMoving);
  send("18A#271010270000");  // set-point acknowledged
  EXPECT_EQ(exchange(), Frames{"20A#2F00409C0000"});
  send("18A#2710204E0000");  // moving, 20000
  exchange();
  EXPECT_EQ(driver->state().mode, GripperMode::kMoving);
  send("18A#2704409C0000");  // target reached
  exchange();
  EXPECT_EQ(driver->state().mode, GripperMode::kIdle);
  EXPECT_DOUBLE_EQ(driver->state().width_m, 0.040);
}

TEST_F(GripperDriverTest, Close_SetsForceBySdoThenHoldsOnStall) {
  bring_up();
  ASSERT_EQ(driver->close(50.0, clock.now()), GripperResult::kAccepted);
  EXPECT_EQ(driver->open(0.02, clock.now()), GripperResult::kBusy) << "force SDO in flight";
  EXPECT_EQ(exchange(),
            (Frames{"60A#2B726000FA000000", "20A#3F0000000000"}));  // 250 permille, pos 0
  send("18A#271010270000");
  EXPECT_EQ(exchange(), Frames{"20A#2F0000000000"});
  send("18A#2744B80B0000");  // reached + object held at 3000 counts
  exchange();
  const GripperState s = driver->state();
  EXPECT_EQ(s.mode, GripperMode::kHolding);
  EXPECT_TRUE(s.object_held);
  EXPECT_DOUBLE_EQ(s.width_m, 0.003);
}

TEST_F(GripperDriverTest, Limits_WidthAndForceAreClamped) {
  bring_up();
  ASSERT_EQ(driver->open(0.5, clock.now()), GripperResult::kAccepted);
  EXPECT_EQ(take(), Frames{"20A#3F00084C0100"});  // 85000 counts = max_width_m
  send("18A#271010270000");
  exchange();
  send("18A#2704084C0100");
  exchange();
  ASSERT_EQ(driver->close(1000.0, clock.now()), GripperResult::kAccepted);
  EXPECT_EQ(take(), Frames{"60A#2B726000F4010000"});  // 100 N of 200 N rated = 500 permille
  EXPECT_EQ(driver->clamped_commands(), 2U);
  EXPECT_EQ(driver->open(std::nan(""), clock.now()), GripperResult::kInvalidArgument);
  EXPECT_EQ(driver->close(-1.0, clock.now()), GripperResult::kInvalidArgument);
}

TEST_F(GripperDriverTest, StaleGrasp_RefusedWithoutFrames) {
  bring_up();
  const TimePoint observed = clock.now();
  clock.advance(501ms);
  EXPECT_EQ(driver->open(0.03, observed), GripperResult::kStale);
  EXPECT_EQ(driver->last_error(), Error::kStaleCommand);
  EXPECT_EQ(driver->open(0.03, clock.now() + 100ms), GripperResult::kStale) << "from the future";
  EXPECT_EQ(take(), Frames{});
  EXPECT_EQ(driver->open(0.03, clock.now() - 499ms), GripperResult::kAccepted);
}

TEST_F(GripperDriverTest, NotReady_BeforeBringUp) {
  EXPECT_EQ(driver->open(0.03, clock.now()), GripperResult::kNotReady);
  EXPECT_EQ(driver->stop(), GripperResult::kNotReady);
  EXPECT_EQ(take(), Frames{});
}

TEST_F(GripperDriverTest, Emergency_QuickStopsAtOnce) {
  bring_up();
  send("08A#1023010000000000");  // EMCY 0x2310 over-current
  EXPECT_EQ(exchange(), Frames{"20A#020010270000"});
  const GripperState s = driver->state();
  EXPECT_EQ(s.mode, GripperMode::kFault);
  EXPECT_EQ(s.fault, GripperFault::kEmergency);
  EXPECT_EQ(s.fault_code, 0x2310);
  EXPECT_EQ(driver->open(0.03, clock.now()), GripperResult::kNotReady);
}

TEST_F(GripperDriverTest, EmergencyErrorReset_IsNotAFault) {
  bring_up();
  send("08A#0000000000000000");
  EXPECT_EQ(exchange(), Frames{});
  EXPECT_EQ(driver->state().mode, GripperMode::kIdle);
}

// Given heartbeats every 100 ms, when they stop, then the quick stop goes out within 2 periods of
// the last heartbeat (consumer time 150 ms) and not before the consumer time.
TEST_F(GripperDriverTest, HeartbeatLoss_QuickStopWithinTwoPeriods) {
  bring_up();
  for (int i = 0; i < 5; ++i) {
    send("70A#05");
    clock.advance(50ms);
    EXPECT_EQ(exchange(), Frames{});
    clock.advance(50ms);
    EXPECT_EQ(exchange(), Frames{});
  }
  send("70A#05");
  exchange();
  const TimePoint last = clock.now();
  Frames got;
  while (got.empty() && clock.now() - last < 300ms) {
    clock.advance(10ms);  // the control loop runs every 10 ms
    got = exchange();
  }
  EXPECT_EQ(got, Frames{"20A#020010270000"});
  EXPECT_GT(clock.now() - last, config.heartbeat_consumer_time());
  EXPECT_LE(clock.now() - last, 2 * config.heartbeat_period);
  EXPECT_EQ(driver->last_error(), Error::kHeartbeatLost);
  EXPECT_EQ(driver->state().fault, GripperFault::kCommunicationLost);
}

TEST_F(GripperDriverTest, NodeLeavesOperational_QuickStop) {
  bring_up();
  send("70A#7F");
  EXPECT_EQ(exchange(), Frames{"20A#020010270000"});
  EXPECT_EQ(driver->last_error(), Error::kNodeStateChanged);
}

TEST_F(GripperDriverTest, NodeReboot_ResetRedoesFullBringUp) {
  bring_up();
  send("70A#00");  // boot-up: the node lost its configuration
  exchange();
  EXPECT_EQ(driver->state().fault, GripperFault::kCommunicationLost);
  ASSERT_EQ(driver->reset_fault(), GripperResult::kAccepted);
  const Frames again = exchange();
  ASSERT_FALSE(again.empty());
  EXPECT_EQ(again.front(), "60A#4000100000000000");
  EXPECT_EQ(again[1], "000#800A");
  EXPECT_EQ(again.back(), "000#010A");
  EXPECT_EQ(again.size(), 23U);
}

TEST_F(GripperDriverTest, SdoTimeout_DuringBringUpAbortsAndFaults) {
  auto_sdo = false;
  ASSERT_EQ(driver->start(), Error::kNone);
  EXPECT_EQ(take(), (Frames{"60A#4000100000000000"}));
  clock.advance(99ms);
  EXPECT_EQ(driver->poll(clock.now()), Error::kNone);
  clock.advance(1ms);
  EXPECT_EQ(driver->poll(clock.now()), Error::kSdoTimeout);
  EXPECT_EQ(take(), Frames{"60A#8000100000000405"});
  EXPECT_EQ(driver->state().mode, GripperMode::kFault);
  EXPECT_EQ(driver->state().fault, GripperFault::kTimeout);
  EXPECT_EQ(driver->error_detail(), "no answer to 0x1000:00 within 100 ms");
}

TEST_F(GripperDriverTest, SdoAbort_StopsBringUpWithCode) {
  aborts[0x6081] = kAbortValueRange;
  ASSERT_EQ(driver->start(), Error::kNone);
  const Frames f = exchange();
  EXPECT_EQ(f.back(), "60A#2381600050C30000") << "nothing after the refused write";
  EXPECT_EQ(driver->last_error(), Error::kSdoAbort);
  EXPECT_EQ(driver->last_abort_code(), kAbortValueRange);
  EXPECT_EQ(driver->state().fault, GripperFault::kConfiguration);
  EXPECT_EQ(driver->error_detail(), "0x6081:00 aborted 0x06090030 (invalid value for parameter)");
}

// Given a node that answers the 0x1000 read with an abort naming 0x1001, then bring-up stops at
// once with kSdoAbort (not a timeout 100 ms later) and the detail names both indices.
TEST_F(GripperDriverTest, SdoAbortWithOtherIndex_ReportedAsAbort) {
  auto_sdo = false;
  ASSERT_EQ(driver->start(), Error::kNone);
  EXPECT_EQ(take(), (Frames{"60A#4000100000000000"}));
  send("58A#8001100000000206");
  EXPECT_EQ(driver->poll(clock.now()), Error::kSdoAbort);
  EXPECT_EQ(take(), Frames{}) << "an abort is not answered";
  EXPECT_EQ(driver->last_abort_code(), kAbortNoObject);
  EXPECT_EQ(driver->last_abort_index(), 0x1001);
  EXPECT_EQ(driver->state().fault, GripperFault::kConfiguration);
  EXPECT_EQ(driver->error_detail(),
            "0x1001:00 aborted 0x06020000 (object does not exist in the object dictionary); the "
            "request was 0x1000:00");
}

// Given a node that is not a CiA 402 drive, when the driver starts, then the only frame it sends
// is the 0x1000 read: no NMT command and no write, so the foreign node is left as it was.
TEST_F(GripperDriverTest, WrongDeviceType_RefusedAndNodeLeftUntouched) {
  od[0x1000] = 0x00000191;  // CiA 401 I/O module
  ASSERT_EQ(driver->start(), Error::kNone);
  EXPECT_EQ(exchange(), (Frames{"60A#4000100000000000"}));
  EXPECT_EQ(driver->last_error(), Error::kWrongDeviceType);
  EXPECT_EQ(driver->refused_value(), 0x00000191U);
  EXPECT_EQ(driver->error_detail(), "0x1000 = 0x00000191 (profile 401, expected 402)");
}

TEST_F(GripperDriverTest, ModeNotAccepted_Refused) {
  od[0x6061] = 3;  // profile velocity
  ASSERT_EQ(driver->start(), Error::kNone);
  const Frames f = exchange();
  EXPECT_EQ(f.back(), "60A#4061600000000000");
  EXPECT_EQ(driver->last_error(), Error::kModeNotAccepted);
  EXPECT_EQ(driver->error_detail(), "0x6061 = 3 (expected 1)");
}

TEST_F(GripperDriverTest, DriveFault_ReadsErrorCodeThenResetReenables) {
  bring_up();
  od[0x603F] = 0x8611;
  send("18A#080210270000");  // Fault
  EXPECT_EQ(exchange(), (Frames{"20A#020010270000", "60A#403F600000000000"}));
  GripperState s = driver->state();
  EXPECT_EQ(s.mode, GripperMode::kFault);
  EXPECT_EQ(s.fault, GripperFault::kDrive);
  EXPECT_EQ(s.fault_code, 0x8611);
  ASSERT_EQ(driver->reset_fault(), GripperResult::kAccepted);
  EXPECT_EQ(take(), Frames{"20A#800010270000"});
  send("18A#080210270000");  // still Fault for one refresh: waits, does not re-fault
  EXPECT_EQ(exchange(), Frames{});
  send("18A#400210270000");
  EXPECT_EQ(exchange(), Frames{"20A#060010270000"});
  send("18A#210210270000");
  EXPECT_EQ(exchange(), Frames{"20A#070010270000"});
  send("18A#230210270000");
  EXPECT_EQ(exchange(), Frames{"20A#0F0010270000"});
  send("18A#270210270000");
  exchange();
  s = driver->state();
  EXPECT_EQ(s.mode, GripperMode::kIdle);
  EXPECT_EQ(s.fault, GripperFault::kNone);
}

TEST_F(GripperDriverTest, MotionWatchdog_QuickStopsAMoveThatNeverArrives) {
  bring_up();
  // 30000 counts at 50000 counts/s: 0.6 s nominal -> watchdog 0.9 s + 0.5 s margin.
  ASSERT_EQ(driver->open(0.040, clock.now()), GripperResult::kAccepted);
  take();
  send("18A#271010270000");
  exchange();
  for (int i = 0; i < 139; ++i) {
    clock.advance(10ms);
    send("70A#05");
    ASSERT_EQ(exchange(), Frames{}) << i;
  }
  clock.advance(10ms);
  send("70A#05");
  EXPECT_EQ(exchange(), Frames{"20A#020010270000"});
  EXPECT_EQ(driver->last_error(), Error::kMotionTimeout);
  EXPECT_EQ(driver->state().fault, GripperFault::kMotionTimeout);
}

TEST_F(GripperDriverTest, SetpointNotAcknowledged_Times_Out) {
  bring_up();
  ASSERT_EQ(driver->open(0.012, clock.now()), GripperResult::kAccepted);
  take();
  clock.advance(100ms);
  send("70A#05");
  exchange();
  clock.advance(100ms);
  send("70A#05");
  exchange();
  clock.advance(100ms);
  send("70A#05");
  exchange();
  clock.advance(100ms);
  send("70A#05");
  exchange();
  clock.advance(100ms);
  send("70A#05");
  EXPECT_EQ(exchange(), Frames{"20A#020010270000"});
  EXPECT_EQ(driver->last_error(), Error::kSetpointTimeout);
}

TEST_F(GripperDriverTest, EnablingStuck_StateTimeout) {
  ASSERT_EQ(driver->start(), Error::kNone);
  exchange();
  send("18A#400210270000");
  exchange();
  for (int i = 0; i < 4; ++i) {
    clock.advance(100ms);
    send("70A#05");
    exchange();
  }
  EXPECT_EQ(driver->state().mode, GripperMode::kStarting);
  clock.advance(100ms);
  send("70A#05");
  exchange();
  EXPECT_EQ(driver->last_error(), Error::kStateTimeout);
}

TEST_F(GripperDriverTest, DriveDisabledByOthers_IsAFault) {
  bring_up();
  send("18A#400210270000");  // someone switched the drive off
  EXPECT_EQ(exchange(), Frames{"20A#020010270000"});
  EXPECT_EQ(driver->last_error(), Error::kDriveDisabled);
}

TEST_F(GripperDriverTest, Stop_QuickStopsThenReenables) {
  bring_up();
  ASSERT_EQ(driver->open(0.040, clock.now()), GripperResult::kAccepted);
  take();
  ASSERT_EQ(driver->stop(), GripperResult::kAccepted);
  EXPECT_EQ(take(), Frames{"20A#020010270000"});
  send("18A#070210270000");  // quick stop active
  EXPECT_EQ(exchange(), Frames{});
  send("18A#400210270000");
  EXPECT_EQ(exchange(), Frames{"20A#060010270000"});
  send("18A#210210270000");
  exchange();
  send("18A#230210270000");
  exchange();
  send("18A#270210270000");
  exchange();
  EXPECT_EQ(driver->state().mode, GripperMode::kIdle);
}

TEST_F(GripperDriverTest, TxQueueFull_FramesRetriedInOrder) {
  bring_up();
  master->set_tx_ready(false);
  ASSERT_EQ(driver->open(0.040, clock.now()), GripperResult::kAccepted);
  EXPECT_EQ(take(), Frames{});
  ASSERT_EQ(driver->stop(), GripperResult::kAccepted);
  master->set_tx_ready(true);
  driver->poll(clock.now());
  EXPECT_EQ(take(), (Frames{"20A#3F00409C0000", "20A#020010270000"}));
  EXPECT_GE(master->counters().tx_retry, 1U);
}

// Given a bus whose transmit queue stays full, when a command's RPDO cannot even be queued, then
// the driver faults through its one fault path: communication lost, and the heartbeat consumer
// disarmed with it (no heartbeat-lost error later replaces the cause).
TEST_F(GripperDriverTest, RpdoRefusedByTheBus_FaultsOnceAsCommunicationLost) {
  bring_up();
  master->set_tx_ready(false);
  int calls = 0;
  while (driver->state().fault == GripperFault::kNone && calls < 1000) {
    (void)driver->stop();
    ++calls;
  }
  ASSERT_LT(calls, 1000) << "the backlog never overflowed";
  EXPECT_EQ(driver->state().fault, GripperFault::kCommunicationLost);
  EXPECT_EQ(driver->last_error(), Error::kBusError);
  clock.advance(1s);  // far beyond the 150 ms heartbeat consumer time
  driver->poll(clock.now());
  EXPECT_EQ(driver->last_error(), Error::kBusError);
  EXPECT_EQ(driver->state().mode, GripperMode::kFault);
}

// Given a set-point waiting for its acknowledgement and a transmit backlog one frame short of its
// 32, when the drive acknowledges and the answer (bit 4 low) is the frame the bus refuses, then the
// driver stays faulted: the handshake does not carry on as if the frame had gone out.
TEST_F(GripperDriverTest, AckAnswerRefusedByTheBus_StaysFaulted) {
  bring_up();
  master->set_tx_ready(false);
  ASSERT_EQ(driver->open(0.040, clock.now()), GripperResult::kAccepted);  // 1 frame queued
  for (int i = 0; i < 15; ++i) {  // bit 4 low, then high again: 2 frames each, 31 queued
    ASSERT_EQ(driver->open(0.040, clock.now()), GripperResult::kAccepted) << i;
  }
  // Bit 4 low takes the last slot; the force SDO is refused, nothing else changes.
  ASSERT_EQ(driver->close(10.0, clock.now()), GripperResult::kBusy);
  ASSERT_EQ(driver->state().fault, GripperFault::kNone);
  send("18A#271010270000");  // set-point acknowledged
  EXPECT_EQ(driver->poll(clock.now()), Error::kBusError);
  EXPECT_EQ(driver->state().mode, GripperMode::kFault);
  EXPECT_EQ(driver->state().fault, GripperFault::kCommunicationLost);
  send("18A#2704409C0000");  // target reached: no longer acted on
  driver->poll(clock.now());
  EXPECT_EQ(driver->state().mode, GripperMode::kFault);
  EXPECT_EQ(driver->last_error(), Error::kBusError);
}

TEST_F(GripperDriverTest, BusOff_ErrorFrameFaults) {
  bring_up();
  master->set_error_frames(true);
  net.inject_error(0x40, {0, 0, 0, 0, 0, 0, 0, 0});
  EXPECT_EQ(driver->poll(clock.now()), Error::kBusError);
  EXPECT_EQ(driver->state().fault, GripperFault::kCommunicationLost);
}

TEST_F(GripperDriverTest, InvalidConfig_RefusedAtStart) {
  GripperConfig bad;
  bad.max_width_m = -1;
  GripperDriver d(*master, clock, bad);
  EXPECT_EQ(d.start(), Error::kInvalidConfig);
  EXPECT_EQ(take(), Frames{});
  EXPECT_FALSE(bad.validate().empty());
  EXPECT_TRUE(config.validate().empty()) << config.validate();
}

}  // namespace
}  // namespace edgegrasp::hal::canopen
