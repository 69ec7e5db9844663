#include "edgegrasp/edge_fw/io/ppm_file.hpp"

#include <gtest/gtest.h>

#include <string>

namespace edgegrasp::edge_fw::io {
namespace {

std::vector<std::uint8_t> bytes(const std::string& s) {
  return {s.begin(), s.end()};
}

TEST(PpmFile, ParsesP6WithComment) {
  auto b = bytes("P6\n# a comment\n2 1\n255\n");
  b.insert(b.end(), {1, 2, 3, 4, 5, 6});
  const auto img = parse_ppm(b);
  ASSERT_TRUE(img) << img.error().describe();
  EXPECT_EQ(img->width, 2);
  EXPECT_EQ(img->height, 1);
  EXPECT_EQ(img->pixels, (std::vector<std::uint8_t>{1, 2, 3, 4, 5, 6}));
}

// Given each bad file, the refusal has its code, where and a message naming the field.
TEST(PpmFile, RefusesBadHeadersAndShortRasters) {
  struct Case {
    const char* text;
    ErrorCode code;
    const char* where;
    const char* message_has;
  };
  const Case cases[] = {
      {"P5\n1 1\n255\n\x01", int8::ErrorCode::kBadMagic, "PPM header", "P6"},
      {"P6\n1 1\n65535\n\x01\x02\x03", int8::ErrorCode::kFieldOutOfRange, "PPM header", "maxval"},
      {"P6\n2 2\n255\n\x01\x02\x03", int8::ErrorCode::kTruncated, "PPM raster",
       "truncated: 3 of 12"},
      {"P6\n99999 1\n255\n", int8::ErrorCode::kFieldOutOfRange, "PPM header", "99999x1"},
      {"P6\n0 1\n255\n", int8::ErrorCode::kFieldOutOfRange, "PPM header", "size"},
      {"P6", int8::ErrorCode::kMalformed, "PPM header", "malformed"},
      {"P6\n1 1\n255", int8::ErrorCode::kMalformed, "PPM header", "malformed"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.text);
    const auto r = parse_ppm(bytes(c.text));
    ASSERT_FALSE(r);
    EXPECT_EQ(r.error().code, c.code);
    EXPECT_EQ(r.error().where, c.where);
    EXPECT_NE(r.error().message.find(c.message_has), std::string::npos) << r.error().message;
  }
}

}  // namespace
}  // namespace edgegrasp::edge_fw::io
