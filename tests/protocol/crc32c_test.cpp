#include "edgegrasp/protocol/crc32c.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <numeric>
#include <random>
#include <string_view>
#include <vector>

namespace ep = edgegrasp::protocol;

namespace {
std::span<const std::uint8_t> bytes(std::string_view s) {
  return {reinterpret_cast<const std::uint8_t*>(s.data()), s.size()};
}
std::uint32_t bitwise(std::span<const std::uint8_t> d, std::uint32_t previous = 0) {
  std::uint32_t crc = ~previous;
  for (auto b : d) {
    crc ^= b;
    for (int i = 0; i < 8; ++i) crc = (crc >> 1) ^ ((crc & 1u) != 0 ? 0x82F63B78u : 0u);
  }
  return ~crc;
}

constexpr std::array kAllPaths{ep::Crc32cPath::kPortable, ep::Crc32cPath::kInstruction,
                               ep::Crc32cPath::kThreeWay, ep::Crc32cPath::kFold,
                               ep::Crc32cPath::kInterleaved};

// The paths this CPU has (the test then forces each one); portable is always among them.
std::vector<ep::Crc32cPath> available_paths() {
  std::vector<ep::Crc32cPath> out;
  for (auto p : kAllPaths) {
    if (ep::crc32c_available(p)) out.push_back(p);
  }
  return out;
}

std::uint32_t portable(std::span<const std::uint8_t> d, std::uint32_t previous = 0) {
  return ep::crc32c_via(ep::Crc32cPath::kPortable, d, previous);
}
}  // namespace

TEST(Crc32c, CheckValue_MatchesCastagnoliStandard) {
  EXPECT_EQ(ep::crc32c(bytes("123456789")), 0xE3069283u);
  EXPECT_EQ(portable(bytes("123456789")), 0xE3069283u);
  EXPECT_EQ(ep::crc32c(bytes("")), 0u);
}

// Given the portable path, it is available on every target; on x86-64 and AArch64 the hardware
// paths are reported as the CPU has them (x86-64: the fold implies three-way implies one chain).
TEST(Crc32c, Availability_PortableAlwaysAndHardwareNested) {
  EXPECT_TRUE(ep::crc32c_available(ep::Crc32cPath::kPortable));
  EXPECT_EQ(ep::crc32c_available(ep::Crc32cPath::kFold),
            ep::crc32c_available(ep::Crc32cPath::kInterleaved));
  if (ep::crc32c_available(ep::Crc32cPath::kFold)) {
    EXPECT_TRUE(ep::crc32c_available(ep::Crc32cPath::kThreeWay));
  }
  if (ep::crc32c_available(ep::Crc32cPath::kThreeWay)) {
    EXPECT_TRUE(ep::crc32c_available(ep::Crc32cPath::kInstruction));
  }
#if !defined(__x86_64__)
  EXPECT_FALSE(ep::crc32c_available(ep::Crc32cPath::kThreeWay));
  EXPECT_FALSE(ep::crc32c_available(ep::Crc32cPath::kFold));
  EXPECT_FALSE(ep::crc32c_available(ep::Crc32cPath::kInterleaved));
#endif
#if !defined(__x86_64__) && !defined(__aarch64__)
  EXPECT_FALSE(ep::crc32c_available(ep::Crc32cPath::kInstruction));
#endif
  for (auto p : available_paths()) RecordProperty(std::string(ep::to_string(p)), "available");
}

// Given the known vectors (the check value and RFC 3720 B.4's four 32-byte buffers), when each
// path this CPU has is forced, then each gives the published CRC.
TEST(Crc32c, KnownVectors_EveryAvailablePath) {
  std::array<std::uint8_t, 32> zeros{};
  std::array<std::uint8_t, 32> ones{};
  ones.fill(0xFF);
  std::array<std::uint8_t, 32> up{};
  std::iota(up.begin(), up.end(), std::uint8_t{0});
  std::array<std::uint8_t, 32> down{};
  for (std::size_t i = 0; i < down.size(); ++i) down[i] = static_cast<std::uint8_t>(31 - i);
  for (auto p : available_paths()) {
    SCOPED_TRACE(std::string(ep::to_string(p)));
    EXPECT_EQ(ep::crc32c_via(p, bytes("123456789")), 0xE3069283u);
    EXPECT_EQ(ep::crc32c_via(p, zeros), 0x8A9136AAu);
    EXPECT_EQ(ep::crc32c_via(p, ones), 0x62A8AB43u);
    EXPECT_EQ(ep::crc32c_via(p, up), 0x46DD794Eu);
    EXPECT_EQ(ep::crc32c_via(p, down), 0x113FDB5Cu);
    EXPECT_EQ(ep::crc32c_via(p, bytes("")), 0u);
    EXPECT_EQ(ep::crc32c_via(p, bytes(""), 0x12345678u), 0x12345678u);
  }
}

// Given random buffers at every length and alignment up to 80 bytes, when the dispatched
// (hardware where present), each forced and the bitwise CRCs are computed, then they agree.
TEST(Crc32c, AllImplementations_AgreeOnEveryLengthAndOffset) {
  std::mt19937 rng(7);
  std::vector<std::uint8_t> buf(96);
  for (auto& b : buf) b = static_cast<std::uint8_t>(rng());
  const auto paths = available_paths();
  for (std::size_t off = 0; off < 8; ++off) {
    for (std::size_t len = 0; len + off <= 88; ++len) {
      std::span<const std::uint8_t> d(buf.data() + off, len);
      const auto want = bitwise(d);
      ASSERT_EQ(ep::crc32c(d), want) << "off " << off << " len " << len;
      for (auto p : paths) {
        ASSERT_EQ(ep::crc32c_via(p, d), want)
            << ep::to_string(p) << " off " << off << " len " << len;
      }
    }
  }
}

TEST(Crc32c, Continuation_EqualsCrcOfConcatenation) {
  const auto whole = ep::crc32c(bytes("hello, grasping world"));
  const auto split = ep::crc32c(bytes(" world"), ep::crc32c(bytes("hello, grasping")));
  EXPECT_EQ(whole, split);
  EXPECT_EQ(portable(bytes(" world"), portable(bytes("hello, grasping"))), whole);
  EXPECT_EQ(whole, bitwise(bytes("hello, grasping world")));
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
      const auto want = portable(d, previous);
      ASSERT_EQ(ep::crc32c(d, previous), want) << "off " << off << " len " << len;
      std::fill(dst.begin(), dst.end(), 0x5A);
      ASSERT_EQ(ep::crc32c_copy(d, dst.data() + 1, previous), want) << "off " << off;
      ASSERT_TRUE(std::equal(d.begin(), d.end(), dst.begin() + 1)) << "len " << len;
      ASSERT_EQ(dst[0], 0x5A);
      ASSERT_EQ(dst[1 + len], 0x5A);
    }
  }
}

// Given random buffers up to 10 KiB (every length below 1 KiB: each 64-byte residue of the fold's
// head and 16-byte tail; past the three-way's 3 KiB round so it loops; past the fold's 3 KiB
// head-merge limit, the interleaved streams' 25 steps) and a random previous CRC, when each
// available path is forced, then it equals the bitwise CRC.
TEST(Crc32c, EveryPath_AgreesWithBitwiseUpTo10KiB) {
  std::mt19937 rng(13);
  std::vector<std::uint8_t> buf(10 * 1024 + 8);
  for (auto& b : buf) b = static_cast<std::uint8_t>(rng());
  const auto paths = available_paths();
  std::vector<std::size_t> lengths;
  for (std::size_t len = 0; len <= 1024; ++len) lengths.push_back(len);
  for (std::size_t len = 1025; len <= 10 * 1024; len += 61) lengths.push_back(len);
  for (std::size_t len : {695u, 696u, 697u, 1071u, 1072u, 3071u, 3072u, 3073u, 4095u, 4096u, 4097u,
                          6144u, 9216u, 9720u, 9721u, 10240u}) {
    lengths.push_back(len);
  }
  for (std::size_t len : lengths) {
    const std::size_t off = len % 8;
    std::span<const std::uint8_t> d(buf.data() + off, len);
    const auto previous = static_cast<std::uint32_t>(rng());
    const auto want = bitwise(d, previous);
    ASSERT_EQ(ep::crc32c(d, previous), want) << "len " << len;
    for (auto p : paths)
      ASSERT_EQ(ep::crc32c_via(p, d, previous), want) << ep::to_string(p) << " len " << len;
  }
}
