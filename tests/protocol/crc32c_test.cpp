#include "edgegrasp/protocol/crc32c.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <string_view>
#include <vector>

namespace ep = edgegrasp::protocol;

namespace {
std::span<const std::uint8_t> bytes(std::string_view s) {
  return {reinterpret_cast<const std::uint8_t*>(s.data()), s.size()};
}
std::uint32_t bitwise(std::span<const std::uint8_t> d) {
  std::uint32_t crc = 0xFFFFFFFFu;
  for (auto b : d) {
    crc ^= b;
    for (int i = 0; i < 8; ++i) crc = (crc >> 1) ^ ((crc & 1u) != 0 ? 0x82F63B78u : 0u);
  }
  return ~crc;
}
}  // namespace

TEST(Crc32c, CheckValue_MatchesCastagnoliStandard) {
  EXPECT_EQ(ep::crc32c(bytes("123456789")), 0xE3069283u);
  EXPECT_EQ(ep::crc32c_portable(bytes("123456789")), 0xE3069283u);
  EXPECT_EQ(ep::crc32c(bytes("")), 0u);
}

// Given random buffers at every length and alignment up to 80 bytes, when the dispatched
// (hardware where present), portable and bitwise CRCs are computed, then they agree.
TEST(Crc32c, AllImplementations_AgreeOnEveryLengthAndOffset) {
  std::mt19937 rng(7);
  std::vector<std::uint8_t> buf(96);
  for (auto& b : buf) b = static_cast<std::uint8_t>(rng());
  for (std::size_t off = 0; off < 8; ++off) {
    for (std::size_t len = 0; len + off <= 88; ++len) {
      std::span<const std::uint8_t> d(buf.data() + off, len);
      const auto want = bitwise(d);
      ASSERT_EQ(ep::crc32c(d), want) << "off " << off << " len " << len;
      ASSERT_EQ(ep::crc32c_portable(d), want) << "off " << off << " len " << len;
    }
  }
}

TEST(Crc32c, Continuation_EqualsCrcOfConcatenation) {
  const auto whole = ep::crc32c(bytes("hello, grasping world"));
  const auto split = ep::crc32c(bytes(" world"), ep::crc32c(bytes("hello, grasping")));
  EXPECT_EQ(whole, split);
  EXPECT_EQ(ep::crc32c_portable(bytes(" world"), ep::crc32c_portable(bytes("hello, grasping"))),
            whole);
}

// Given random buffers of 0..2100 bytes at 8 alignments and a random previous CRC (the folding
// path starts at 256 bytes and has a branch per 64- and 16-byte tail), when the dispatched CRC
// and the copying CRC are computed, then both equal the portable loop and the copy is exact,
// touching no byte outside it.
TEST(Crc32c, FoldingAndCopying_AgreeWithPortableOnLongInputs) {
  std::mt19937 rng(11);
  std::vector<std::uint8_t> buf(2200);
  for (auto& b : buf) b = static_cast<std::uint8_t>(rng());
  std::vector<std::uint8_t> dst(2200);
  for (std::size_t off = 0; off < 8; ++off) {
    for (std::size_t len = 0; len + off <= 2100; len += (len < 600 ? 1 : 7)) {
      std::span<const std::uint8_t> d(buf.data() + off, len);
      const auto previous = static_cast<std::uint32_t>(rng());
      const auto want = ep::crc32c_portable(d, previous);
      ASSERT_EQ(ep::crc32c(d, previous), want) << "off " << off << " len " << len;
      std::fill(dst.begin(), dst.end(), 0x5A);
      ASSERT_EQ(ep::crc32c_copy(d, dst.data() + 1, previous), want) << "off " << off;
      ASSERT_TRUE(std::equal(d.begin(), d.end(), dst.begin() + 1)) << "len " << len;
      ASSERT_EQ(dst[0], 0x5A);
      ASSERT_EQ(dst[1 + len], 0x5A);
    }
  }
}
