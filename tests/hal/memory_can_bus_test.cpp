#include "edgegrasp/hal/sim/memory_can_bus.hpp"

#include <gtest/gtest.h>

#include <array>

namespace edgegrasp::hal::sim {
namespace {

using namespace std::chrono_literals;

TEST(MemoryCanBus, Send_DeliversToOthersInOrderWithTimestamps) {
  VirtualClock clock;
  MemoryCanNetwork net(clock);
  auto a = net.attach();
  auto b = net.attach();
  ASSERT_EQ(a->send(CanFrame::make(0x100, {1})), CanResult::kOk);
  clock.advance(5ms);
  ASSERT_EQ(a->send(CanFrame::make(0x101, {2})), CanResult::kOk);
  CanFrame f;
  ASSERT_EQ(b->receive(f), CanResult::kOk);
  EXPECT_EQ(f.id, 0x100U);
  const TimePoint t0 = f.timestamp;
  ASSERT_EQ(b->receive(f), CanResult::kOk);
  EXPECT_EQ(f.id, 0x101U);
  EXPECT_EQ(f.timestamp - t0, 5ms);
  EXPECT_EQ(b->receive(f), CanResult::kWouldBlock);
  EXPECT_EQ(a->receive(f), CanResult::kWouldBlock) << "own frames only with receive_own";
  EXPECT_EQ(a->counters().tx_confirmed, 2U);
  ASSERT_EQ(net.log().size(), 2U);
}

TEST(MemoryCanBus, Filters_RejectAndCount) {
  VirtualClock clock;
  MemoryCanNetwork net(clock);
  auto a = net.attach();
  auto b = net.attach();
  const std::array filters{CanFilter{0x180, 0x780, false}};
  ASSERT_EQ(b->set_filters(filters), CanResult::kOk);
  a->send(CanFrame::make(0x18A, {}));
  a->send(CanFrame::make(0x20A, {}));
  CanFrame f;
  ASSERT_EQ(b->receive(f), CanResult::kOk);
  EXPECT_EQ(f.id, 0x18AU);
  EXPECT_EQ(b->receive(f), CanResult::kWouldBlock);
  EXPECT_EQ(b->counters().rx_filtered, 1U);
}

TEST(MemoryCanBus, Overflow_CountsDrops) {
  VirtualClock clock;
  MemoryCanNetwork net(clock);
  auto a = net.attach();
  auto b = net.attach(2);
  for (int i = 0; i < 5; ++i) a->send(CanFrame::make(0x100, {}));
  EXPECT_EQ(b->pending(), 2U);
  EXPECT_EQ(b->counters().rx_dropped, 3U);
}

TEST(MemoryCanBus, TxBusy_IsWouldBlockAndCounted) {
  VirtualClock clock;
  MemoryCanNetwork net(clock);
  auto a = net.attach();
  a->set_tx_ready(false);
  EXPECT_EQ(a->send(CanFrame::make(0x100, {})), CanResult::kWouldBlock);
  EXPECT_EQ(a->counters().tx_retry, 1U);
  EXPECT_TRUE(net.log().empty());
}

TEST(MemoryCanBus, InvalidFrame_Rejected) {
  VirtualClock clock;
  MemoryCanNetwork net(clock);
  auto a = net.attach();
  CanFrame bad = CanFrame::make(0x100, {});
  bad.len = 9;
  EXPECT_EQ(a->send(bad), CanResult::kInvalid);
  bad.len = 0;
  bad.id = 0x800;  // 12 bits in a standard frame
  EXPECT_EQ(a->send(bad), CanResult::kInvalid);
}

TEST(MemoryCanBus, ErrorFrames_OnlyWhenEnabled) {
  VirtualClock clock;
  MemoryCanNetwork net(clock);
  auto a = net.attach();
  auto b = net.attach();
  ASSERT_EQ(b->set_error_frames(true), CanResult::kOk);
  net.inject_error(0x40, {0, 0, 0, 0, 0, 0, 0, 0});  // CAN_ERR_BUSOFF
  CanFrame f;
  EXPECT_EQ(a->receive(f), CanResult::kWouldBlock);
  ASSERT_EQ(b->receive(f), CanResult::kOk);
  EXPECT_TRUE(f.error());
  EXPECT_EQ(f.id, 0x40U);
  EXPECT_EQ(b->counters().error_frames, 1U);
}

TEST(MemoryCanBus, NetworkGone_PortReportsDown) {
  VirtualClock clock;
  auto net = std::make_unique<MemoryCanNetwork>(clock);
  auto a = net->attach();
  net.reset();
  CanFrame f;
  EXPECT_EQ(a->send(CanFrame::make(0x1, {})), CanResult::kDown);
  EXPECT_EQ(a->receive(f), CanResult::kDown);
}

}  // namespace
}  // namespace edgegrasp::hal::sim
