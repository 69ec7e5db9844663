#include "edgegrasp/hal/linux/yuyv_to_rgb.hpp"

#include <gtest/gtest.h>

#include <vector>

namespace edgegrasp::hal::linuxhal {
namespace {

TEST(YuyvToRgb, Convert_Bt601ReferenceColours) {
  // Y U Y V for black (16,128), white (235,128) and pure red (81,90,240) in limited range.
  const std::vector<uint8_t> yuyv{16, 128, 235, 128, 81, 90, 81, 240};
  std::vector<uint8_t> rgb(12);
  ASSERT_TRUE(yuyv_to_rgb(yuyv, 4, 1, 8, rgb));
  EXPECT_EQ((std::vector<uint8_t>(rgb.begin(), rgb.begin() + 6)),
            (std::vector<uint8_t>{0, 0, 0, 255, 255, 255}));
  EXPECT_GE(rgb[6], 254);  // red
  EXPECT_LE(rgb[7], 1);
  EXPECT_LE(rgb[8], 1);
}

TEST(YuyvToRgb, Convert_HonoursStridePadding) {
  // Two rows of two pixels, 8-byte stride (4 padding bytes a row).
  const std::vector<uint8_t> yuyv{235, 128, 235, 128, 9, 9, 9, 9, 16, 128, 16, 128};
  std::vector<uint8_t> rgb(12, 7);
  ASSERT_TRUE(yuyv_to_rgb(yuyv, 2, 2, 8, rgb));
  EXPECT_EQ(rgb[0], 255);
  EXPECT_EQ(rgb[6], 0);
  EXPECT_EQ(rgb[11], 0);
}

TEST(YuyvToRgb, Convert_ClampsOutOfRange) {
  const std::vector<uint8_t> yuyv{255, 255, 0, 255};
  std::vector<uint8_t> rgb(6);
  ASSERT_TRUE(yuyv_to_rgb(yuyv, 2, 1, 4, rgb));
  EXPECT_EQ(rgb[0], 255);
  EXPECT_EQ(rgb[2], 255);
  EXPECT_EQ(rgb[3], 184);  // Y=0, V=255: (298 * -16 + 409 * 127 + 128) >> 8 = 184
}

TEST(YuyvToRgb, Convert_RejectsBadSizes) {
  std::vector<uint8_t> yuyv(8);
  std::vector<uint8_t> rgb(12);
  EXPECT_FALSE(yuyv_to_rgb(yuyv, 3, 1, 8, rgb)) << "odd width";
  EXPECT_FALSE(yuyv_to_rgb(yuyv, 4, 2, 8, rgb)) << "input too short";
  EXPECT_FALSE(yuyv_to_rgb(yuyv, 4, 1, 6, rgb)) << "stride below 2*width";
  std::vector<uint8_t> small(11);
  EXPECT_FALSE(yuyv_to_rgb(yuyv, 4, 1, 8, small));
}

}  // namespace
}  // namespace edgegrasp::hal::linuxhal
