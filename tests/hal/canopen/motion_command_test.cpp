// One move's handshake: the controlwords the motion command asks for at each statusword, the force
// write before a close (in-memory bus, virtual time) and the set-point timeout.
#include "edgegrasp/hal/canopen/motion_command.hpp"

#include <gtest/gtest.h>

#include <string>

#include "edgegrasp/hal/canopen/protocol.hpp"
#include "edgegrasp/test_support/sdo_bus_fixture.hpp"

namespace edgegrasp::hal::canopen {
namespace {

using namespace std::chrono_literals;
using Stage = MotionCommand::Stage;
using Force = MotionCommand::Force;

// Statuswords in Operation enabled (0x0227) with the profile position bits.
constexpr uint16_t kEnabled = 0x0227;
constexpr uint16_t kAcked = kEnabled | cia402::kSwSetpointAck;
constexpr uint16_t kReached = kEnabled | cia402::kSwTargetReached;
constexpr uint16_t kHeld = kReached | cia402::kSwObjectHeld;

// The bus, the client for node 0x0A and sent()/reply(): tests/support.
class MotionCommandTest : public test_support::SdoBusFixture {
 protected:
  MotionCommand motion{sdo, 500ms};

  void SetUp() override { motion.reset(10000); }
};

TEST_F(MotionCommandTest, Open_HandshakeToIdle) {
  EXPECT_EQ(motion.stage(), Stage::kIdle);
  EXPECT_EQ(motion.target(), 10000);
  ASSERT_EQ(motion.request(40000, std::nullopt, clock.now()), Error::kNone);
  EXPECT_EQ(motion.target(), 40000);
  EXPECT_EQ(sent(), "<none>") << "the caller sends the set-point";
  EXPECT_FALSE(motion.moving());
  motion.setpoint_sent(clock.now());
  EXPECT_EQ(motion.stage(), Stage::kAwaitAck);
  EXPECT_TRUE(motion.moving());
  EXPECT_TRUE(motion.needs_edge());
  EXPECT_EQ(motion.on_statusword(kEnabled), std::nullopt);
  EXPECT_EQ(motion.on_statusword(kAcked), std::optional<uint16_t>{0x002F}) << "bit 4 low";
  EXPECT_EQ(motion.stage(), Stage::kAwaitReached);
  EXPECT_FALSE(motion.needs_edge());
  EXPECT_EQ(motion.on_statusword(kAcked | cia402::kSwTargetReached), std::nullopt);
  EXPECT_EQ(motion.stage(), Stage::kAwaitReached) << "reached counts once bit 12 is clear";
  EXPECT_EQ(motion.on_statusword(kReached), std::nullopt);
  EXPECT_EQ(motion.stage(), Stage::kIdle);
  EXPECT_FALSE(motion.moving());
}

TEST_F(MotionCommandTest, ReachedOnAnObject_Holds) {
  motion.request(0, std::nullopt, clock.now());
  motion.setpoint_sent(clock.now());
  motion.on_statusword(kAcked);
  motion.on_statusword(kHeld);
  EXPECT_EQ(motion.stage(), Stage::kHolding);
  EXPECT_FALSE(motion.moving());
}

// Given a close, then 0x6072 is written first, and the set-point is due only once the node
// confirmed the write.
TEST_F(MotionCommandTest, Close_WritesTheForceFirst) {
  ASSERT_EQ(motion.request(0, uint16_t{250}, clock.now()), Error::kNone);
  EXPECT_EQ(sent(), "60A#2B726000FA000000");
  EXPECT_EQ(motion.stage(), Stage::kSettingForce);
  EXPECT_FALSE(motion.moving());
  EXPECT_EQ(motion.poll_force(), Force::kBusy);
  reply("58A#6072600000000000");
  EXPECT_EQ(motion.poll_force(), Force::kSet);
  EXPECT_EQ(sdo.status(), SdoClient::Status::kIdle);
}

TEST_F(MotionCommandTest, ForceRefused_ConfigurationFault) {
  motion.request(0, uint16_t{250}, clock.now());
  sent();
  reply("58A#8072600030000906");
  EXPECT_EQ(motion.poll_force(), Force::kFailed);
  EXPECT_EQ(motion.failure().error, Error::kSdoAbort);
  EXPECT_EQ(motion.failure().kind, GripperFault::kConfiguration);
  EXPECT_FALSE(motion.failure().quick_stop);
  EXPECT_FALSE(motion.failure().needs_bringup);
  EXPECT_EQ(motion.stage(), Stage::kIdle);
}

TEST_F(MotionCommandTest, ForceUnanswered_TimeoutFault) {
  motion.request(0, uint16_t{250}, clock.now());
  sent();
  clock.advance(100ms);
  sdo.poll(clock.now());
  EXPECT_EQ(motion.poll_force(), Force::kFailed);
  EXPECT_EQ(motion.failure().error, Error::kSdoTimeout);
  EXPECT_EQ(motion.failure().kind, GripperFault::kTimeout);
}

// Given the SDO channel taken by another transfer, when a close comes, then it is refused with
// the stage unchanged (the new target is kept, as the driver has always done).
TEST_F(MotionCommandTest, SdoChannelTaken_CloseRefused) {
  ASSERT_EQ(sdo.upload(0x6041, 0, clock.now()), Error::kNone);
  sent();
  EXPECT_EQ(motion.request(0, uint16_t{250}, clock.now()), Error::kBusy);
  EXPECT_EQ(motion.stage(), Stage::kIdle);
  EXPECT_EQ(motion.target(), 0);
  EXPECT_EQ(sent(), "<none>");
}

TEST_F(MotionCommandTest, SetpointNotAcknowledged_TimesOutWithQuickStop) {
  motion.request(40000, std::nullopt, clock.now());
  motion.setpoint_sent(clock.now());
  clock.advance(499ms);
  EXPECT_FALSE(motion.check_timeout(clock.now()));
  clock.advance(1ms);
  const Fault late = motion.check_timeout(clock.now());
  EXPECT_EQ(late.error, Error::kSetpointTimeout);
  EXPECT_EQ(late.kind, GripperFault::kTimeout);
  EXPECT_TRUE(late.quick_stop);
  motion.on_statusword(kAcked);
  EXPECT_FALSE(motion.check_timeout(clock.now())) << "an acknowledged set-point has no timeout";
}

}  // namespace
}  // namespace edgegrasp::hal::canopen
