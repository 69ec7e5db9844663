#include "edgegrasp/hal/sim/ppm_image.hpp"

#include <gtest/gtest.h>

#include <string>

namespace edgegrasp::hal::sim {
namespace {

std::vector<uint8_t> bytes(const std::string& s) {
  return {s.begin(), s.end()};
}

TEST(PpmImage, Decode_P6WithComment) {
  auto file = bytes("P6\n# made by hand\n2 1\n255\n");
  for (int v : {10, 20, 30, 40, 50, 60}) file.push_back(static_cast<uint8_t>(v));
  PpmHeader h;
  std::string err;
  ASSERT_TRUE(parse_ppm_header(file, h, err)) << err;
  EXPECT_EQ(h.width, 2U);
  EXPECT_EQ(h.height, 1U);
  std::vector<uint8_t> rgb(6);
  ASSERT_TRUE(decode_ppm(file, h, rgb, err)) << err;
  EXPECT_EQ(rgb, (std::vector<uint8_t>{10, 20, 30, 40, 50, 60}));
}

TEST(PpmImage, Decode_P5ReplicatesAndRescales) {
  auto file = bytes("P5 2 1 15\n");
  file.push_back(15);
  file.push_back(0);
  PpmHeader h;
  std::string err;
  ASSERT_TRUE(parse_ppm_header(file, h, err)) << err;
  std::vector<uint8_t> rgb(6);
  ASSERT_TRUE(decode_ppm(file, h, rgb, err));
  EXPECT_EQ(rgb, (std::vector<uint8_t>{255, 255, 255, 0, 0, 0}));
}

TEST(PpmImage, Header_RejectsBadInputWithReason) {
  PpmHeader h;
  std::string err;
  for (const char* text : {"P3\n1 1\n255\n...", "P6\n0 1\n255\n", "P6\n1 1\n65535\n",
                           "P6\n1 1\n255\n", "P6\n99999 1\n255\n", "P6 1"}) {
    err.clear();
    EXPECT_FALSE(parse_ppm_header(bytes(text), h, err)) << text;
    EXPECT_FALSE(err.empty()) << text;
  }
}

// The one header parser (also edge_fw/io's): each refusal has its own status and text.
TEST(PpmImage, ReadHeader_NamesEachRefusal) {
  const struct {
    const char* text;
    PpmStatus status;
  } cases[] = {
      {"P3\n1 1\n255\n...", PpmStatus::kBadMagic},   {"P6 1", PpmStatus::kMalformed},
      {"P6\n0 1\n255\n", PpmStatus::kSizeRange},     {"P6\n99999 1\n255\n", PpmStatus::kSizeRange},
      {"P6\n1 1\n65535\n", PpmStatus::kMaxvalRange}, {"P6\n1 1\n255", PpmStatus::kNoSeparator},
      {"P6\n1 1\n255\n", PpmStatus::kTruncated},     {"P5\n2 1\n255\n\x01\x02", PpmStatus::kOk},
  };
  for (const auto& c : cases) {
    PpmHeader h;
    EXPECT_EQ(read_ppm_header(bytes(c.text), h), c.status) << c.text;
    std::string err;
    EXPECT_EQ(parse_ppm_header(bytes(c.text), h, err), c.status == PpmStatus::kOk) << c.text;
    if (c.status != PpmStatus::kOk) {
      EXPECT_EQ(err, to_string(c.status)) << c.text;
    }
  }
  PpmHeader h;
  ASSERT_EQ(read_ppm_header(bytes("P6\n99999 1\n255\n"), h), PpmStatus::kSizeRange);
  EXPECT_EQ(h.width, 99999U);  // the fields read before the refusal, for the caller's message
}

TEST(PpmImage, Encode_ThenDecodeRoundTrips) {
  const std::vector<uint8_t> rgb{1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12};
  const auto file = encode_ppm(2, 2, rgb);
  PpmHeader h;
  std::string err;
  ASSERT_TRUE(parse_ppm_header(file, h, err));
  std::vector<uint8_t> out(12);
  ASSERT_TRUE(decode_ppm(file, h, out, err));
  EXPECT_EQ(out, rgb);
}

}  // namespace
}  // namespace edgegrasp::hal::sim
