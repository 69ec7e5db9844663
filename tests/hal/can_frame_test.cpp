#include "edgegrasp/hal/can_frame.hpp"

#include <gtest/gtest.h>

namespace edgegrasp::hal {
namespace {

TEST(CanFrame, ToString_StandardExtendedRemoteError) {
  EXPECT_EQ(to_string(CanFrame::make(0x60A, {0x40, 0x41, 0x60, 0x00})), "60A#40416000");
  CanFrame ext;
  ext.id = 0x1234567;
  ext.flags = CanFrame::kExtended;
  ext.len = 1;
  ext.data[0] = 0xAB;
  EXPECT_EQ(to_string(ext), "01234567#AB");
  CanFrame rtr;
  rtr.id = 0x70A;
  rtr.flags = CanFrame::kRemote;
  EXPECT_EQ(to_string(rtr), "70A#R");
  CanFrame err = CanFrame::make(0, {0, 4});
  err.id = 0x4;
  err.flags = CanFrame::kError;
  EXPECT_EQ(to_string(err), "20000004#0004");
  EXPECT_EQ(to_string(CanFrame::make(0x000, {})), "000#");
}

TEST(CanFrame, Parse_RoundTripsCansendForms) {
  for (const char* text : {"60A#2B176000F4010000", "000#0100", "70A#R", "1FFFFFFF#00", "123#"}) {
    const auto frame = parse_can_frame(text);
    ASSERT_TRUE(frame.has_value()) << text;
    EXPECT_EQ(to_string(*frame), text);
  }
  const auto dotted = parse_can_frame("123#11.22.33");
  ASSERT_TRUE(dotted.has_value());
  EXPECT_EQ(dotted->len, 3);
  EXPECT_EQ(dotted->data[2], 0x33);
}

TEST(CanFrame, Parse_RejectsMalformed) {
  for (const char* text : {"", "#00", "12#00", "800#00", "123#0", "123#GG",
                           "123#112233445566778899", "2000000000#00", "123"}) {
    EXPECT_FALSE(parse_can_frame(text).has_value()) << text;
  }
}

TEST(CanFrame, Equality_IgnoresTimestampAndBytesBeyondLen) {
  CanFrame a = CanFrame::make(0x181, {1, 2});
  CanFrame b = a;
  b.timestamp = TimePoint{Duration{42}};
  b.data[5] = 9;
  EXPECT_EQ(a, b);
  b.data[1] = 3;
  EXPECT_FALSE(a == b);
}

}  // namespace
}  // namespace edgegrasp::hal
