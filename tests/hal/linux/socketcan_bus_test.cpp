#include "edgegrasp/hal/linux/socketcan_bus.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cstdlib>

namespace edgegrasp::hal::linuxhal {
namespace {

using namespace std::chrono_literals;

const char* vcan() {
  return std::getenv("EDGEGRASP_CAN_IFACE");
}

#define REQUIRE_VCAN() \
  if (vcan() == nullptr) GTEST_SKIP() << "set EDGEGRASP_CAN_IFACE (run by tests/hil)"

TEST(SocketCanBus, Open_MissingInterfaceHasClearError) {
  std::string err;
  EXPECT_EQ(SocketCanBus::open("nocan7", err), nullptr);
  EXPECT_TRUE(err.find("no CAN interface 'nocan7'") != std::string::npos ||
              err.find("unsupported by this kernel") != std::string::npos)
      << err;
  EXPECT_EQ(SocketCanBus::open("", err), nullptr);
  EXPECT_EQ(SocketCanBus::open(std::string(40, 'x'), err), nullptr);
}

TEST(SocketCanBus, Vcan_ExchangesFramesWithConfirmationAndTimestamps) {
  REQUIRE_VCAN();
  std::string err;
  auto a = SocketCanBus::open(vcan(), err);
  ASSERT_NE(a, nullptr) << err;
  auto b = SocketCanBus::open(vcan(), err);
  ASSERT_NE(b, nullptr) << err;
  const TimePoint before = SteadyClock{}.now();
  for (uint8_t i = 0; i < 50; ++i)
    ASSERT_EQ(a->send(CanFrame::make(0x123, {i, 0xAA})), CanResult::kOk);
  CanFrame ext;
  ext.id = 0x1ABCDE;
  ext.flags = CanFrame::kExtended;
  ext.len = 1;
  ASSERT_EQ(a->send(ext), CanResult::kOk);
  CanFrame f;
  for (uint8_t i = 0; i < 50; ++i) {
    ASSERT_TRUE(b->wait_readable(1000ms));
    ASSERT_EQ(b->receive(f), CanResult::kOk);
    EXPECT_EQ(f.id, 0x123U);
    EXPECT_EQ(f.data[0], i) << "in order";
    EXPECT_GE(f.timestamp + 50ms, before) << "kernel stamp mapped to the monotonic clock";
    EXPECT_LE(f.timestamp, SteadyClock{}.now() + 50ms);
  }
  ASSERT_TRUE(b->wait_readable(1000ms));
  ASSERT_EQ(b->receive(f), CanResult::kOk);
  EXPECT_TRUE(f.extended());
  EXPECT_EQ(f.id, 0x1ABCDEU);
  // Own frames come back flagged MSG_CONFIRM: counted as confirmed, never delivered.
  for (int i = 0; i < 100 && a->counters().tx_confirmed < 51; ++i) {
    a->wait_readable(10ms);
    EXPECT_EQ(a->receive(f), CanResult::kWouldBlock);
  }
  EXPECT_EQ(a->counters().tx_confirmed, 51U);
  EXPECT_EQ(a->counters().tx_frames, 51U);
  EXPECT_EQ(a->counters().rx_frames, 0U);
}

TEST(SocketCanBus, Vcan_SoftwareFiltersCount) {
  REQUIRE_VCAN();
  std::string err;
  auto a = SocketCanBus::open(vcan(), err);
  auto b = SocketCanBus::open(vcan(), err);
  ASSERT_NE(b, nullptr) << err;
  const std::array filters{CanFilter{0x180, 0x780, false}};
  ASSERT_EQ(b->set_filters(filters), CanResult::kOk);
  a->send(CanFrame::make(0x20A, {}));
  a->send(CanFrame::make(0x18A, {1}));
  CanFrame f;
  ASSERT_TRUE(b->wait_readable(1000ms));
  for (int i = 0; i < 100 && b->receive(f) != CanResult::kOk; ++i) b->wait_readable(10ms);
  EXPECT_EQ(f.id, 0x18AU);
  EXPECT_EQ(b->counters().rx_filtered, 1U);
}

TEST(SocketCanBus, Vcan_RejectsInvalidFrames) {
  REQUIRE_VCAN();
  std::string err;
  auto a = SocketCanBus::open(vcan(), err);
  ASSERT_NE(a, nullptr) << err;
  CanFrame bad = CanFrame::make(0x7FF, {});
  bad.len = 9;
  EXPECT_EQ(a->send(bad), CanResult::kInvalid);
  EXPECT_EQ(a->set_error_frames(true), CanResult::kOk);
}

// Flooding a receiver that never reads must show up as kernel drops (SO_RXQ_OVFL), and a sender
// outrunning the queue must see kWouldBlock, never a silent loss.
TEST(SocketCanBus, Vcan_OverflowIsCountedNotSilent) {
  REQUIRE_VCAN();
  std::string err;
  auto a = SocketCanBus::open(vcan(), err);
  auto b = SocketCanBus::open(vcan(), err);
  ASSERT_NE(b, nullptr) << err;
  uint64_t sent = 0;
  for (int i = 0; i < 20000; ++i) {
    if (a->send(CanFrame::make(0x100, {static_cast<uint8_t>(i)})) == CanResult::kOk) ++sent;
  }
  CanFrame f;
  uint64_t got = 0;
  while (b->receive(f) == CanResult::kOk) ++got;
  // The kernel reports drops (SO_RXQ_OVFL) with the next frame queued after them: one more frame
  // brings the count up to date.
  ASSERT_EQ(a->send(CanFrame::make(0x101, {})), CanResult::kOk);
  ++sent;
  ASSERT_TRUE(b->wait_readable(1000ms));
  while (b->receive(f) == CanResult::kOk) ++got;
  const CanCounters c = b->counters();
  EXPECT_EQ(got + c.rx_dropped, sent)
      << "every sent frame is either received or counted as dropped";
  EXPECT_GT(c.rx_dropped + a->counters().tx_retry, 0U);
}

}  // namespace
}  // namespace edgegrasp::hal::linuxhal
