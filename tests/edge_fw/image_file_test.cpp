#include "edgegrasp/edge_fw/model/image_file.hpp"

#include <gtest/gtest.h>

#include <string>

namespace edgegrasp::edge_fw::model {
namespace {

std::vector<std::uint8_t> bytes(const std::string& s) {
  return {s.begin(), s.end()};
}

TEST(ImageFile, ParsesP6WithComment) {
  auto b = bytes("P6\n# a comment\n2 1\n255\n");
  b.insert(b.end(), {1, 2, 3, 4, 5, 6});
  std::string err;
  const auto img = parse_ppm(b, &err);
  ASSERT_TRUE(img) << err;
  EXPECT_EQ(img->width, 2);
  EXPECT_EQ(img->height, 1);
  EXPECT_EQ(img->pixels, (std::vector<std::uint8_t>{1, 2, 3, 4, 5, 6}));
}

TEST(ImageFile, RefusesBadHeadersAndShortRasters) {
  std::string err;
  EXPECT_FALSE(parse_ppm(bytes("P5\n1 1\n255\n\x01"), &err));
  EXPECT_NE(err.find("P6"), std::string::npos);
  EXPECT_FALSE(parse_ppm(bytes("P6\n1 1\n65535\n\x01\x02\x03"), &err));
  EXPECT_NE(err.find("maxval"), std::string::npos);
  EXPECT_FALSE(parse_ppm(bytes("P6\n2 2\n255\n\x01\x02\x03"), &err));
  EXPECT_NE(err.find("truncated"), std::string::npos);
  EXPECT_FALSE(parse_ppm(bytes("P6\n99999 1\n255\n"), &err));
  EXPECT_FALSE(parse_ppm(bytes("P6\n0 1\n255\n"), &err));
  EXPECT_FALSE(parse_ppm(bytes("P6"), &err));
}

}  // namespace
}  // namespace edgegrasp::edge_fw::model
