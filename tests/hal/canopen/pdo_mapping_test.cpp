#include "edgegrasp/hal/canopen/pdo_mapping.hpp"

#include <gtest/gtest.h>

namespace edgegrasp::hal::canopen {
namespace {

TEST(PdoMapping, Configuration_FollowsCia301Order) {
  PdoConfig t;
  t.direction = PdoDirection::kTransmit;
  t.number = 1;
  t.node = 0x0A;
  t.event_timer_ms = 50;
  t.entries = {{0x6041, 0, 16}, {0x6064, 0, 32}};
  const auto w = pdo_configuration(t);
  ASSERT_EQ(w.size(), 8U);
  EXPECT_EQ(w[0].index, 0x1800);
  EXPECT_EQ(w[0].value, 0x8000018AU);
  EXPECT_EQ(w[1].index, 0x1A00);
  EXPECT_EQ(w[1].value, 0U);
  EXPECT_EQ(w[2].value, 0x60410010U);
  EXPECT_EQ(w[3].value, 0x60640020U);
  EXPECT_EQ(w[4].value, 2U);
  EXPECT_EQ(w[5].sub, 2);
  EXPECT_EQ(w[6].sub, 5);
  EXPECT_EQ(w[6].value, 50U);
  EXPECT_EQ(w[7].value, 0x18AU);
  EXPECT_EQ(t.bytes(), 6U);
}

TEST(PdoMapping, PackUnpack_LittleEndianRoundTrip) {
  const std::vector<PdoEntry> e{{0x6040, 0, 16}, {0x607A, 0, 32}};
  const std::array<uint32_t, 2> v{0x003F, 0xFFFFFFFE};  // -2 counts
  const CanFrame f = pack_pdo(0x20A, e, v);
  EXPECT_EQ(to_string(f), "20A#3F00FEFFFFFF");
  std::array<uint32_t, 2> out{};
  ASSERT_TRUE(unpack_pdo(f, e, out));
  EXPECT_EQ(out, v);
  CanFrame short_frame = f;
  short_frame.len = 5;
  EXPECT_FALSE(unpack_pdo(short_frame, e, out));
}

TEST(PdoMapping, Entry_EncodesAndDecodes) {
  constexpr PdoEntry e{0x607A, 0, 32};
  static_assert(e.encoded() == 0x607A0020);
  constexpr PdoEntry d = PdoEntry::decode(0x60410010);
  static_assert(d.index == 0x6041 && d.sub == 0 && d.bits == 16);
}

}  // namespace
}  // namespace edgegrasp::hal::canopen
