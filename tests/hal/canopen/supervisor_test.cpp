// The supervisor on frames and virtual time: which heartbeats and EMCYs are faults under which
// Watch, heartbeat loss after the consumer time, and the command watchdog's deadline.
#include "edgegrasp/hal/canopen/supervisor.hpp"

#include <gtest/gtest.h>

namespace edgegrasp::hal::canopen {
namespace {

using namespace std::chrono_literals;
using Watch = Supervisor::Watch;

constexpr Watch kConfiguring{.emergencies = true, .configured = false, .operational = false};
constexpr Watch kRunning{.emergencies = true, .configured = true, .operational = true};
constexpr Watch kFaulted{.emergencies = false, .configured = true, .operational = false};

class SupervisorTest : public ::testing::Test {
 protected:
  VirtualClock clock;
  GripperConfig config;  // node 0x0A, heartbeat 100 ms (consumer 150 ms), 50000 counts/s
  Supervisor supervisor{config};

  Supervisor::Verdict offer(const char* text, const Watch& watch) {
    return supervisor.on_frame(*parse_can_frame(text), clock.now(), watch);
  }
};

// Given a node being configured, a boot-up is expected; once configured, it means the node lost
// its configuration: a fault asking for the whole bring-up, without a quick stop (RPDOs are gone).
TEST_F(SupervisorTest, BootUp_AFaultOnceConfigured) {
  const Supervisor::Verdict early = offer("70A#00", kConfiguring);
  EXPECT_TRUE(early.consumed);
  EXPECT_FALSE(early.fault);
  for (const Watch& watch : {kRunning, kFaulted}) {
    const Fault f = offer("70A#00", watch).fault;
    EXPECT_EQ(f.error, Error::kNodeStateChanged);
    EXPECT_EQ(f.kind, GripperFault::kCommunicationLost);
    EXPECT_FALSE(f.quick_stop);
    EXPECT_TRUE(f.needs_bringup);
  }
}

TEST_F(SupervisorTest, LeavingOperational_QuickStopWhileRpdoLive) {
  for (const char* state : {"70A#7F", "70A#04"}) {
    const Fault f = offer(state, kRunning).fault;
    EXPECT_EQ(f.error, Error::kNodeStateChanged) << state;
    EXPECT_TRUE(f.quick_stop);
    EXPECT_TRUE(f.needs_bringup);
    EXPECT_FALSE(offer(state, kFaulted).fault) << state;
    EXPECT_FALSE(offer(state, kConfiguring).fault) << state;
  }
  EXPECT_FALSE(offer("70A#05", kRunning).fault);
  EXPECT_FALSE(offer("70A#85", kRunning).fault) << "bit 7 is the node-guarding toggle";
}

TEST_F(SupervisorTest, Emergency_QuickStopWithItsCodeUnlessFaulted) {
  const Supervisor::Verdict v = offer("08A#1023010000000000", kRunning);
  EXPECT_TRUE(v.consumed);
  EXPECT_EQ(v.fault.error, Error::kEmergency);
  EXPECT_EQ(v.fault.kind, GripperFault::kEmergency);
  EXPECT_EQ(v.fault.code, 0x2310);
  EXPECT_TRUE(v.fault.quick_stop);
  EXPECT_FALSE(v.fault.needs_bringup);
  EXPECT_TRUE(offer("08A#1023010000000000", kConfiguring).fault);
  const Supervisor::Verdict faulted = offer("08A#1023010000000000", kFaulted);
  EXPECT_TRUE(faulted.consumed);
  EXPECT_FALSE(faulted.fault);
}

TEST_F(SupervisorTest, EmergencyErrorReset_ConsumedNoFault) {
  const Supervisor::Verdict v = offer("08A#0000000000000000", kRunning);
  EXPECT_TRUE(v.consumed);
  EXPECT_FALSE(v.fault);
}

TEST_F(SupervisorTest, OtherFrames_NotConsumed) {
  for (const char* text : {"70B#05", "08B#1023010000000000", "08A#10230100", "18A#270210270000",
                           "58A#6017100000000000"}) {
    const Supervisor::Verdict v = offer(text, kRunning);
    EXPECT_FALSE(v.consumed) << text;
    EXPECT_FALSE(v.fault) << text;
  }
}

// Given an armed consumer (150 ms), then silence is reported once, at the first poll past the
// consumer time since the last heartbeat, and supervision stops with it.
TEST_F(SupervisorTest, HeartbeatSilence_LostOncePastTheConsumerTime) {
  supervisor.arm(clock.now());
  clock.advance(100ms);
  offer("70A#05", kRunning);
  clock.advance(150ms);
  EXPECT_FALSE(supervisor.poll_heartbeat(clock.now())) << "150 ms is not yet past";
  clock.advance(1ms);
  const Fault lost = supervisor.poll_heartbeat(clock.now());
  EXPECT_EQ(lost.error, Error::kHeartbeatLost);
  EXPECT_EQ(lost.kind, GripperFault::kCommunicationLost);
  EXPECT_TRUE(lost.quick_stop);
  EXPECT_TRUE(lost.needs_bringup);
  EXPECT_FALSE(supervisor.armed());
  clock.advance(1s);
  EXPECT_FALSE(supervisor.poll_heartbeat(clock.now()));
}

TEST_F(SupervisorTest, Disarmed_SilenceIsNoFault) {
  supervisor.arm(clock.now());
  supervisor.disarm();
  clock.advance(1s);
  EXPECT_FALSE(supervisor.poll_heartbeat(clock.now()));
}

// Given 30000 counts at 50000 counts/s (0.6 s nominal), then the watchdog fires at 1.5 x 0.6 s +
// the 500 ms margin = 1.4 s, in either direction.
TEST_F(SupervisorTest, Watchdog_OneAndAHalfTravelTimesPlusMargin) {
  const TimePoint t0 = clock.now();
  supervisor.arm_watchdog(t0, 10000, 40000);
  EXPECT_EQ(supervisor.watchdog_deadline(), t0 + 1400ms);
  EXPECT_FALSE(supervisor.check_watchdog(t0 + 1399ms));
  const Fault late = supervisor.check_watchdog(t0 + 1400ms);
  EXPECT_EQ(late.error, Error::kMotionTimeout);
  EXPECT_EQ(late.kind, GripperFault::kMotionTimeout);
  EXPECT_TRUE(late.quick_stop);
  supervisor.arm_watchdog(t0, 40000, 10000);
  EXPECT_EQ(supervisor.watchdog_deadline(), t0 + 1400ms);
  supervisor.arm_watchdog(t0, 5000, 5000);
  EXPECT_EQ(supervisor.watchdog_deadline(), t0 + 500ms) << "no distance: the margin alone";
}

}  // namespace
}  // namespace edgegrasp::hal::canopen
