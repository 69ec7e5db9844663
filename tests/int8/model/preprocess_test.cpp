#include "edgegrasp/int8/model/preprocess.hpp"

#include <gtest/gtest.h>

#include <vector>

namespace edgegrasp::int8::model {
namespace {

// A 2×2 image padded to 3×4: q = pixel − 128, the last column and row replicated.
TEST(Preprocess, SubtractsAndReplicatesBottomRight) {
  const std::vector<std::uint8_t> rgb = {0, 128, 255, 10,  20,  30,    // row 0: p00, p01
                                         1, 2,   3,   200, 201, 202};  // row 1: p10, p11
  std::vector<std::int8_t> out(3 * 4 * 3, 99);
  preprocess_rgb(rgb, 2, 2, 3, 4, out);
  const auto px = [&](int y, int x, int c) {
    return out[static_cast<std::size_t>((y * 4 + x) * 3 + c)];
  };
  EXPECT_EQ(px(0, 0, 0), -128);
  EXPECT_EQ(px(0, 0, 1), 0);
  EXPECT_EQ(px(0, 0, 2), 127);
  EXPECT_EQ(px(0, 1, 0), 10 - 128);
  EXPECT_EQ(px(0, 2, 0), 10 - 128);  // replicated column
  EXPECT_EQ(px(0, 3, 2), 30 - 128);
  EXPECT_EQ(px(1, 3, 1), 201 - 128);
  EXPECT_EQ(px(2, 0, 0), 1 - 128);    // replicated row
  EXPECT_EQ(px(2, 3, 2), 202 - 128);  // replicated corner
}

TEST(Preprocess, NoPadding_IsAPlainShift) {
  const std::vector<std::uint8_t> rgb = {5, 6, 7};
  std::vector<std::int8_t> out(3);
  preprocess_rgb(rgb, 1, 1, 1, 1, out);
  EXPECT_EQ(out, (std::vector<std::int8_t>{-123, -122, -121}));
}

}  // namespace
}  // namespace edgegrasp::int8::model
