#include <gtest/gtest.h>

#include <random>
#include <vector>

#include "edgegrasp/entropy/rans_decoder.hpp"
#include "edgegrasp/entropy/rans_encoder.hpp"
#include "random_tables.hpp"

namespace edgegrasp::entropy {
namespace {

using test::OwnedTable;

// Given random tables (skewed or flat, any range incl. single-symbol and full int8) and random
// values drawn mostly from the table with some escapes, decode(encode(v)) == v.
TEST(RansRoundTrip, RandomTablesAndValues_DecodeToTheInput) {
  test::Rng rng(12345);
  for (int trial = 0; trial < 300; ++trial) {
    const std::uint32_t channels = 1 + rng() % 17;
    std::vector<OwnedTable> owned;
    for (std::uint32_t c = 0; c < channels; ++c) {
      const int kind = static_cast<int>(rng() % 4);
      std::int32_t min_value = static_cast<std::int32_t>(rng() % 256) - 128;
      std::uint32_t n = 1 + rng() % static_cast<std::uint32_t>(128 - min_value);
      if (kind == 0) n = 1;  // single-symbol table
      if (kind == 1) {
        min_value = -128;
        n = 256;
      }  // full range: escape never used
      owned.push_back(test::random_table(rng, min_value, n, (rng() & 1u) != 0));
    }
    const CodingTables tables = test::make_tables(owned);
    const std::size_t count = channels * (rng() % 300);
    std::vector<std::int8_t> values(count);
    for (std::size_t i = 0; i < count; ++i) {
      const OwnedTable& t = owned[i % channels];
      if (rng() % 8 == 0) {
        values[i] = static_cast<std::int8_t>(static_cast<int>(rng() % 256) - 128);
      } else {
        const auto n = static_cast<std::uint32_t>(t.freq.size() - 1);
        values[i] = static_cast<std::int8_t>(t.min_value + static_cast<std::int32_t>(rng() % n));
      }
    }
    std::vector<std::uint8_t> stream(max_encoded_bytes(count));
    const EncodeResult enc = rans_encode(values, tables, stream);
    ASSERT_EQ(enc.error, Error::kOk);
    ASSERT_EQ(enc.bytes % 2, 0u);
    ASSERT_GE(enc.bytes, 4u);
    std::vector<std::int8_t> decoded(count);
    const DecodeResult dec = rans_decode(std::span(stream).first(enc.bytes), tables, decoded);
    ASSERT_EQ(dec.error, Error::kOk) << to_string(dec.error) << " trial " << trial;
    ASSERT_EQ(decoded, values) << "trial " << trial;
  }
}

// Worst case: every value escapes through a table whose escape has f = 1; the stream must still
// fit max_encoded_bytes().
TEST(RansRoundTrip, AllEscapesWithRareEscape_FitsTheBound) {
  OwnedTable t{0, {65535, 1}};
  const CodingTables tables = test::make_tables({t});
  std::vector<std::int8_t> values(1000);
  for (std::size_t i = 0; i < values.size(); ++i) {
    values[i] = static_cast<std::int8_t>(static_cast<int>(i % 255) - 127);
    if (values[i] == 0) values[i] = -128;
  }
  std::vector<std::uint8_t> stream(max_encoded_bytes(values.size()));
  const EncodeResult enc = rans_encode(values, tables, stream);
  ASSERT_EQ(enc.error, Error::kOk);
  // 16 bits per escape (f = 1) + 8 raw bits: about 3 bytes a value.
  EXPECT_GT(enc.bytes, 2900u);
  std::vector<std::int8_t> decoded(values.size());
  ASSERT_EQ(rans_decode(std::span(stream).first(enc.bytes), tables, decoded).error, Error::kOk);
  EXPECT_EQ(decoded, values);
}

// A skewed table compresses: 10 000 values of a symbol with p ≈ 0.99 cost well under a bit each.
TEST(RansRoundTrip, SkewedTable_CompressesBelowOneBitPerValue) {
  OwnedTable t{-1, {300, 64936, 300}};
  const CodingTables tables = test::make_tables({t});
  std::vector<std::int8_t> values(10000, 0);
  std::vector<std::uint8_t> stream(max_encoded_bytes(values.size()));
  const EncodeResult enc = rans_encode(values, tables, stream);
  ASSERT_EQ(enc.error, Error::kOk);
  EXPECT_LT(enc.bytes, 10000u / 8u);
  std::vector<std::int8_t> decoded(values.size());
  ASSERT_EQ(rans_decode(std::span(stream).first(enc.bytes), tables, decoded).error, Error::kOk);
  EXPECT_EQ(decoded, values);
}

}  // namespace
}  // namespace edgegrasp::entropy
