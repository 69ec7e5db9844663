// The CiA 402 enabler on statuswords alone: which controlword answers which state, once, and the
// state timeout.
#include "edgegrasp/hal/canopen/cia402_enabler.hpp"

#include <gtest/gtest.h>

#include "edgegrasp/hal/canopen/cia402.hpp"

namespace edgegrasp::hal::canopen {
namespace {

using namespace std::chrono_literals;
using Step = Cia402Enabler::Step;

// Statuswords (bits 0..6 per CiA 402 table 30, with voltage enabled and remote where drives set
// them).
constexpr uint16_t kSwitchOnDisabled = 0x0240;
constexpr uint16_t kReadyToSwitchOn = 0x0221;
constexpr uint16_t kSwitchedOn = 0x0223;
constexpr uint16_t kOperationEnabled = 0x0227;
constexpr uint16_t kNotReady = 0x0200;
constexpr uint16_t kQuickStopActive = 0x0207;
constexpr uint16_t kFaultReaction = 0x020F;
constexpr uint16_t kFault = 0x0208;

class Cia402EnablerTest : public ::testing::Test {
 protected:
  VirtualClock clock;
  Cia402Enabler enabler{500ms};

  /// The controlword answering `sw`, or -1 when the step is not kCommand.
  int answer(uint16_t sw) {
    return enabler.on_statusword(sw, clock.now()) == Step::kCommand ? enabler.command() : -1;
  }
};

TEST_F(Cia402EnablerTest, Walk_ShutdownSwitchOnEnableThenEnabled) {
  enabler.begin(clock.now());
  EXPECT_EQ(answer(kSwitchOnDisabled), cia402::kCwShutdown);
  EXPECT_EQ(answer(kReadyToSwitchOn), cia402::kCwSwitchOn);
  EXPECT_EQ(answer(kSwitchedOn), cia402::kCwEnableOperation);
  EXPECT_EQ(enabler.on_statusword(kOperationEnabled, clock.now()), Step::kEnabled);
}

// Given a state already answered, when the drive's TPDO refreshes it, then nothing is sent again;
// after a quick stop the walk starts over and the same state is answered anew.
TEST_F(Cia402EnablerTest, RefreshOfAnsweredState_NotAnsweredTwice) {
  enabler.begin(clock.now());
  EXPECT_EQ(answer(kSwitchOnDisabled), cia402::kCwShutdown);
  EXPECT_EQ(enabler.on_statusword(kSwitchOnDisabled, clock.now()), Step::kWait);
  enabler.begin_after_quick_stop(clock.now());
  EXPECT_EQ(answer(kSwitchOnDisabled), cia402::kCwShutdown);
}

TEST_F(Cia402EnablerTest, StatesTheDriveLeavesByItself_Waited) {
  enabler.begin(clock.now());
  EXPECT_EQ(enabler.on_statusword(kNotReady, clock.now()), Step::kWait);
  EXPECT_EQ(answer(kSwitchOnDisabled), cia402::kCwShutdown);
  EXPECT_EQ(enabler.on_statusword(kQuickStopActive, clock.now()), Step::kWait);
  EXPECT_EQ(enabler.on_statusword(kSwitchOnDisabled, clock.now()), Step::kWait)
      << "passing a waited state does not forget the answered one";
}

TEST_F(Cia402EnablerTest, FaultStatusword_IsAFault) {
  enabler.begin(clock.now());
  EXPECT_EQ(enabler.on_statusword(kFault, clock.now()), Step::kFault);
  EXPECT_EQ(enabler.on_statusword(kFaultReaction, clock.now()), Step::kFault);
  EXPECT_FALSE(enabler.fault_reset_pending());
}

// Given a fault reset sent, when the drive still reports Fault, then that is waited for; once it
// reports another state, a Fault is a new fault again.
TEST_F(Cia402EnablerTest, AfterFaultReset_FaultWaitedUntilAnotherState) {
  enabler.begin_after_fault_reset(clock.now());
  EXPECT_TRUE(enabler.fault_reset_pending());
  EXPECT_EQ(enabler.on_statusword(kFault, clock.now()), Step::kWait);
  EXPECT_EQ(enabler.on_statusword(kFaultReaction, clock.now()), Step::kWait);
  EXPECT_EQ(answer(kSwitchOnDisabled), cia402::kCwShutdown);
  EXPECT_FALSE(enabler.fault_reset_pending());
  EXPECT_EQ(enabler.on_statusword(kFault, clock.now()), Step::kFault);
}

TEST_F(Cia402EnablerTest, QuickStop_KeepsAPendingFaultResetAndBeginDropsIt) {
  enabler.begin_after_fault_reset(clock.now());
  enabler.begin_after_quick_stop(clock.now());
  EXPECT_EQ(enabler.on_statusword(kFault, clock.now()), Step::kWait);
  enabler.begin(clock.now());
  EXPECT_EQ(enabler.on_statusword(kFault, clock.now()), Step::kFault);
}

// Given a 500 ms state timeout, then it runs from begin and again from each command sent, and a
// statusword that needs no command does not extend it.
TEST_F(Cia402EnablerTest, StateTimeout_FromBeginAndEachCommand) {
  enabler.begin(clock.now());
  clock.advance(300ms);
  EXPECT_EQ(answer(kSwitchOnDisabled), cia402::kCwShutdown);  // due 800 ms after begin
  clock.advance(400ms);
  EXPECT_EQ(enabler.on_statusword(kSwitchOnDisabled, clock.now()), Step::kWait);
  clock.advance(99ms);
  EXPECT_FALSE(enabler.check_timeout(clock.now()));
  clock.advance(1ms);
  const Fault late = enabler.check_timeout(clock.now());
  EXPECT_EQ(late.error, Error::kStateTimeout);
  EXPECT_EQ(late.kind, GripperFault::kTimeout);
  EXPECT_FALSE(late.quick_stop);
  EXPECT_FALSE(late.needs_bringup);
}

}  // namespace
}  // namespace edgegrasp::hal::canopen
