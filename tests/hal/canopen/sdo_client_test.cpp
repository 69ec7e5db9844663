#include "edgegrasp/hal/canopen/sdo_client.hpp"

#include <gtest/gtest.h>

#include <string>

#include "edgegrasp/hal/canopen/protocol.hpp"
#include "edgegrasp/test_support/sdo_bus_fixture.hpp"

namespace edgegrasp::hal::canopen {
namespace {

using namespace std::chrono_literals;

// The bus, the client for node 0x0A and sent()/reply(): tests/support.
class SdoClientTest : public test_support::SdoBusFixture {};

TEST_F(SdoClientTest, Download_SizesGiveCommandBytes) {
  ASSERT_EQ(sdo.download(0x1017, 0, 100, 2, clock.now()), Error::kNone);
  EXPECT_EQ(sent(), "60A#2B17100064000000");
  EXPECT_EQ(sdo.download(0x1017, 0, 100, 2, clock.now()), Error::kBusy);
  reply("58A#6017100000000000");
  EXPECT_EQ(sdo.status(), SdoClient::Status::kDone);
  sdo.clear();
  ASSERT_EQ(sdo.download(0x6060, 0, 0x1FF, 1, clock.now()), Error::kNone);
  EXPECT_EQ(sent(), "60A#2F606000FF000000") << "bytes beyond the size are zero";
  reply("58A#6060600000000000");
  sdo.clear();
  ASSERT_EQ(sdo.download(0x1400, 1, 0x8000020A, 4, clock.now()), Error::kNone);
  EXPECT_EQ(sent(), "60A#230014010A020080");
}

TEST_F(SdoClientTest, Upload_ExpeditedWithAndWithoutSize) {
  ASSERT_EQ(sdo.upload(0x6041, 0, clock.now()), Error::kNone);
  EXPECT_EQ(sent(), "60A#4041600000000000");
  reply("58A#4B41600027CCCCCC");
  ASSERT_EQ(sdo.status(), SdoClient::Status::kDone);
  EXPECT_EQ(sdo.value(), 0xCC27U);
  EXPECT_EQ(sdo.value_size(), 2);
  sdo.clear();
  ASSERT_EQ(sdo.upload(0x1000, 0, clock.now()), Error::kNone);
  sent();
  reply("58A#4200100092010200");  // size not indicated: 4 bytes
  EXPECT_EQ(sdo.value(), 0x00020192U);
}

TEST_F(SdoClientTest, Abort_FromServerKeepsCode) {
  ASSERT_EQ(sdo.download(0x6081, 0, 1, 4, clock.now()), Error::kNone);
  sent();
  reply("58A#8081600030000906");
  EXPECT_EQ(sdo.status(), SdoClient::Status::kFailed);
  EXPECT_EQ(sdo.error(), Error::kSdoAbort);
  EXPECT_EQ(sdo.abort_code(), kAbortValueRange);
  EXPECT_EQ(sent(), "<none>") << "a server abort is not answered";
}

// Given an upload of 0x1000:00, when the server aborts naming 0x1001:00 (it parsed our request
// differently), then the transfer ends at once as an abort with that code and index, unanswered.
TEST_F(SdoClientTest, Abort_WithOtherIndexStillEndsTheTransfer) {
  ASSERT_EQ(sdo.upload(0x1000, 0, clock.now()), Error::kNone);
  sent();
  reply("58A#8001100000000206");
  EXPECT_EQ(sdo.status(), SdoClient::Status::kFailed);
  EXPECT_EQ(sdo.error(), Error::kSdoAbort);
  EXPECT_EQ(sdo.abort_code(), kAbortNoObject);
  EXPECT_EQ(sdo.abort_index(), 0x1001);
  EXPECT_EQ(sdo.abort_sub(), 0);
  EXPECT_EQ(sdo.index(), 0x1000);
  EXPECT_EQ(sent(), "<none>") << "an abort is not answered";
  clock.advance(200ms);
  sdo.poll(clock.now());
  EXPECT_EQ(sdo.error(), Error::kSdoAbort) << "no timeout afterwards";
  EXPECT_EQ(sent(), "<none>");
}

TEST_F(SdoClientTest, Timeout_SendsAbort05040000) {
  ASSERT_EQ(sdo.upload(0x1000, 0, clock.now()), Error::kNone);
  sent();
  clock.advance(99ms);
  sdo.poll(clock.now());
  EXPECT_EQ(sdo.status(), SdoClient::Status::kBusy);
  clock.advance(1ms);
  sdo.poll(clock.now());
  EXPECT_EQ(sdo.status(), SdoClient::Status::kFailed);
  EXPECT_EQ(sdo.error(), Error::kSdoTimeout);
  EXPECT_EQ(sent(), "60A#8000100000000405");
}

TEST_F(SdoClientTest, WrongIndexOrSegmented_IsProtocolErrorAndAborted) {
  ASSERT_EQ(sdo.upload(0x1000, 0, clock.now()), Error::kNone);
  sent();
  reply("58A#4300110092010200");
  EXPECT_EQ(sdo.error(), Error::kSdoProtocol);
  EXPECT_EQ(sent(), "60A#8000100001000405");
  sdo.clear();
  ASSERT_EQ(sdo.upload(0x1008, 0, clock.now()), Error::kNone);
  sent();
  reply("58A#4108100010000000");  // segmented upload initiate
  EXPECT_EQ(sdo.error(), Error::kSdoProtocol);
}

// Given 0x1008 = "edgegrasp-gripper" (17 bytes), when read with upload_segmented(), then the
// initiate is followed by segment requests with alternating toggle until c = 1.
TEST_F(SdoClientTest, UploadSegmented_CollectsTheSegments) {
  ASSERT_EQ(sdo.upload_segmented(0x1008, 0, clock.now()), Error::kNone);
  EXPECT_EQ(sent(), "60A#4008100000000000");
  reply("58A#4108100011000000");
  EXPECT_EQ(sent(), "60A#6000000000000000");
  reply("58A#0065646765677261");
  EXPECT_EQ(sent(), "60A#7000000000000000");
  reply("58A#1073702D67726970");
  EXPECT_EQ(sent(), "60A#6000000000000000");
  reply("58A#0970657200000000");
  EXPECT_EQ(sent(), "<none>");
  ASSERT_EQ(sdo.status(), SdoClient::Status::kDone);
  EXPECT_TRUE(sdo.segmented());
  const auto d = sdo.data();
  EXPECT_EQ(std::string(d.begin(), d.end()), "edgegrasp-gripper");
  sdo.clear();
  ASSERT_EQ(sdo.upload_segmented(0x1018, 1, clock.now()), Error::kNone);
  sent();
  reply("58A#431810016A0E0000");
  EXPECT_FALSE(sdo.segmented()) << "an expedited answer is fine too";
  EXPECT_EQ(sdo.data().size(), 4U);
}

TEST_F(SdoClientTest, UploadSegmented_ToggleErrorAborts) {
  ASSERT_EQ(sdo.upload_segmented(0x1008, 0, clock.now()), Error::kNone);
  sent();
  reply("58A#4108100011000000");
  sent();
  reply("58A#1065646765677261");  // toggle 1 where 0 is due
  EXPECT_EQ(sdo.error(), Error::kSdoProtocol);
  EXPECT_EQ(sent(), "60A#8008100000000305");
}

TEST_F(SdoClientTest, OtherNodesAndUnsolicited_AreIgnored) {
  reply("58B#6017100000000000");
  EXPECT_EQ(sdo.status(), SdoClient::Status::kIdle);
  reply("58A#6017100000000000");
  EXPECT_EQ(sdo.status(), SdoClient::Status::kIdle);
}

}  // namespace
}  // namespace edgegrasp::hal::canopen
