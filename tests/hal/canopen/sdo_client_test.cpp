#include "edgegrasp/hal/canopen/sdo_client.hpp"

#include <gtest/gtest.h>

#include "edgegrasp/hal/canopen/protocol.hpp"
#include "edgegrasp/hal/sim/memory_can_bus.hpp"

namespace edgegrasp::hal::canopen {
namespace {

using namespace std::chrono_literals;

class SdoClientTest : public ::testing::Test {
 protected:
  VirtualClock clock;
  sim::MemoryCanNetwork net{clock};
  std::unique_ptr<sim::MemoryCanPort> master = net.attach();
  std::unique_ptr<sim::MemoryCanPort> node = net.attach();
  Transmitter tx{*master};
  SdoClient sdo{tx, 0x0A, 100ms};

  std::string sent() {
    CanFrame f;
    if (node->receive(f) != CanResult::kOk) return "<none>";
    return to_string(f);
  }
  void reply(const char* text) {
    ASSERT_EQ(node->send(*parse_can_frame(text)), CanResult::kOk);
    CanFrame f;
    while (master->receive(f) == CanResult::kOk) sdo.on_frame(f);
  }
};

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

TEST_F(SdoClientTest, OtherNodesAndUnsolicited_AreIgnored) {
  reply("58B#6017100000000000");
  EXPECT_EQ(sdo.status(), SdoClient::Status::kIdle);
  reply("58A#6017100000000000");
  EXPECT_EQ(sdo.status(), SdoClient::Status::kIdle);
}

}  // namespace
}  // namespace edgegrasp::hal::canopen
