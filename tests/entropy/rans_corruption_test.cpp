#include <gtest/gtest.h>

#include <random>
#include <vector>

#include "edgegrasp/entropy/rans_decoder.hpp"
#include "edgegrasp/entropy/rans_encoder.hpp"
#include "random_tables.hpp"

namespace edgegrasp::entropy {
namespace {

struct Fixture {
  std::vector<test::OwnedTable> owned;
  CodingTables tables;
  std::vector<std::int8_t> values;
  std::vector<std::uint8_t> stream;
};

Fixture make_fixture(std::uint32_t seed) {
  test::Rng rng(seed);
  Fixture f;
  for (int c = 0; c < 3; ++c) f.owned.push_back(test::random_table(rng, -4, 9, true));
  f.tables = test::make_tables(f.owned);
  f.values.resize(3 * 40);
  for (auto& v : f.values) v = static_cast<std::int8_t>(static_cast<int>(rng() % 13) - 6);
  f.stream.resize(max_encoded_bytes(f.values.size()));
  const EncodeResult r = rans_encode(f.values, f.tables, f.stream);
  EXPECT_EQ(r.error, Error::kOk);
  f.stream.resize(r.bytes);
  return f;
}

// Given a valid stream, when any whole number of words is cut from its end, then the decoder
// reports kStreamTruncated: it follows the encoder's path word for word and needs the lost ones.
TEST(RansCorruption, EveryTruncation_IsReportedAsTruncated) {
  const Fixture f = make_fixture(7);
  std::vector<std::int8_t> out(f.values.size());
  for (std::size_t len = 0; len < f.stream.size(); len += 2) {
    const DecodeResult r = rans_decode(std::span(f.stream).first(len), f.tables, out);
    EXPECT_EQ(r.error, Error::kStreamTruncated) << "length " << len;
  }
  for (std::size_t len = 1; len < f.stream.size(); len += 2) {
    EXPECT_EQ(rans_decode(std::span(f.stream).first(len), f.tables, out).error,
              Error::kStreamOddLength);
  }
}

TEST(RansCorruption, AppendedWords_AreTrailingBytes) {
  const Fixture f = make_fixture(8);
  std::vector<std::int8_t> out(f.values.size());
  for (std::size_t extra = 2; extra <= 8; extra += 2) {
    std::vector<std::uint8_t> longer = f.stream;
    longer.resize(longer.size() + extra, 0x5A);
    EXPECT_EQ(rans_decode(longer, f.tables, out).error, Error::kStreamTrailingBytes);
  }
  // Asking for fewer values than were coded also leaves bytes (or a wrong state) behind.
  std::vector<std::int8_t> fewer(f.values.size() - 3);
  EXPECT_NE(rans_decode(f.stream, f.tables, fewer).error, Error::kOk);
}

// Given a valid stream, when one bit flips, the decoder either refuses it or decodes
// out.size() values, never touching memory outside its spans (ASan checks the latter).
TEST(RansCorruption, EveryBitFlip_IsRefusedOrDecodesInBounds) {
  const Fixture f = make_fixture(9);
  std::vector<std::int8_t> out(f.values.size());
  std::size_t refused = 0;
  std::size_t flips = 0;
  for (std::size_t byte = 0; byte < f.stream.size(); ++byte) {
    for (int bit = 0; bit < 8; ++bit) {
      std::vector<std::uint8_t> s = f.stream;
      s[byte] = static_cast<std::uint8_t>(s[byte] ^ (1u << bit));
      const DecodeResult r = rans_decode(s, f.tables, out);
      ++flips;
      if (r.error != Error::kOk) {
        ++refused;
        EXPECT_TRUE(r.error == Error::kStreamTruncated || r.error == Error::kStreamTrailingBytes ||
                    r.error == Error::kStreamBadFinalState);
      } else {
        EXPECT_EQ(r.values_decoded, out.size());
      }
    }
  }
  // The final-state and length checks catch most flips (1250 of 1440 with this fixture); the rest
  // decode to other values, which is all a coder without a checksum can promise.
  EXPECT_GT(refused * 10, flips * 8);
}

TEST(RansCorruption, FinalStateMismatch_IsItsOwnError) {
  // [0] with table {0: 32768, esc: 32768} is 02 00 00 00; 02 00 01 00 decodes value 0 and leaves
  // x = 32768·2 + 1 = 65537 ≠ 2^16 with every byte consumed.
  CodingTables t;
  const std::vector<std::uint16_t> freq = {32768, 32768};
  const ChannelTableView v[] = {{0, freq}};
  ASSERT_EQ(t.assign(v).error, Error::kOk);
  const std::vector<std::uint8_t> s = {0x02, 0x00, 0x01, 0x00};
  std::vector<std::int8_t> out(1);
  EXPECT_EQ(rans_decode(s, t, out).error, Error::kStreamBadFinalState);
}

TEST(RansCorruption, RandomGarbage_NeverCrashes) {
  const Fixture f = make_fixture(10);
  test::Rng rng(11);
  std::vector<std::int8_t> out(f.values.size());
  for (int i = 0; i < 2000; ++i) {
    std::vector<std::uint8_t> s(2 * (rng() % 80));
    for (auto& b : s) b = static_cast<std::uint8_t>(rng());
    const DecodeResult r = rans_decode(s, f.tables, out);
    EXPECT_LE(r.values_decoded, out.size());
  }
}

}  // namespace
}  // namespace edgegrasp::entropy
