// Indexed coding (codec v2): value i coded with table table_index[i]. The golden stream is
// training/codec/golden_indexed.py's (tests/data/entropy/indexed/): the 64 Laplace scale tables,
// 4096 values with their indices, and the Python coder's bitstream.
#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <stdexcept>
#include <string>
#include <vector>

#include "edgegrasp/entropy/rans_indexed.hpp"
#include "random_tables.hpp"

namespace edgegrasp::entropy {
namespace {

using test::OwnedTable;

std::vector<std::uint8_t> read_file(const std::string& name) {
  const std::filesystem::path path =
      std::filesystem::path(EDGEGRASP_TEST_DATA_DIR) / "entropy" / "indexed" / name;
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("missing " + path.string());
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

std::uint32_t le32(const std::vector<std::uint8_t>& b, std::size_t at) {
  if (at + 4 > b.size()) throw std::runtime_error("tables.bin truncated");
  return static_cast<std::uint32_t>(b[at]) | (static_cast<std::uint32_t>(b[at + 1]) << 8) |
         (static_cast<std::uint32_t>(b[at + 2]) << 16) |
         (static_cast<std::uint32_t>(b[at + 3]) << 24);
}

// tables.bin: consecutive ENTR records of FORMAT.md section 4 (i32 min_c, u32 n_c,
// u16[n_c + 1], padded to 4 bytes).
std::vector<OwnedTable> read_tables() {
  const std::vector<std::uint8_t> b = read_file("tables.bin");
  std::vector<OwnedTable> tables;
  std::size_t at = 0;
  while (at < b.size()) {
    OwnedTable t;
    t.min_value = static_cast<std::int32_t>(le32(b, at));
    const std::uint32_t n = le32(b, at + 4);
    at += 8;
    if (n > 256 || at + 2 * (n + 1) > b.size()) throw std::runtime_error("bad table record");
    for (std::uint32_t i = 0; i <= n; ++i, at += 2) {
      t.freq.push_back(static_cast<std::uint16_t>(b[at] | (b[at + 1] << 8)));
    }
    at += (4 - (2 * (n + 1)) % 4) % 4;
    tables.push_back(std::move(t));
  }
  return tables;
}

std::vector<std::int8_t> as_int8(const std::vector<std::uint8_t>& b) {
  std::vector<std::int8_t> v(b.size());
  std::memcpy(v.data(), b.data(), b.size());
  return v;
}

TEST(RansIndexedGolden, DecodesThePythonStreamAndReencodesItBitExactly) {
  const std::vector<OwnedTable> owned = read_tables();
  ASSERT_EQ(owned.size(), 64u);
  const CodingTables tables = test::make_tables(owned);
  const std::vector<std::int8_t> values = as_int8(read_file("values.bin"));
  const std::vector<std::uint8_t> index = read_file("indices.bin");
  const std::vector<std::uint8_t> stream = read_file("stream.bin");
  ASSERT_EQ(values.size(), 4096u);
  ASSERT_EQ(index.size(), values.size());

  std::vector<std::int8_t> decoded(values.size());
  const DecodeResult dec = rans_decode_indexed(stream, index, tables, decoded);
  ASSERT_EQ(dec.error, Error::kOk) << to_string(dec.error) << " at " << dec.values_decoded;
  EXPECT_EQ(decoded, values);

  std::vector<std::uint8_t> out(max_encoded_bytes(values.size()));
  const EncodeResult enc = rans_encode_indexed(values, index, tables, out);
  ASSERT_EQ(enc.error, Error::kOk);
  out.resize(enc.bytes);
  EXPECT_EQ(out, stream);
}

// Random table sets (1 … 64 tables, any range) and random indices: decode(encode(v)) == v.
TEST(RansIndexed, RandomTablesAndIndices_DecodeToTheInput) {
  test::Rng rng(1616);
  for (int trial = 0; trial < 200; ++trial) {
    const std::uint32_t count = 1 + rng() % 64;
    std::vector<OwnedTable> owned;
    for (std::uint32_t c = 0; c < count; ++c) {
      const std::int32_t min_value = static_cast<std::int32_t>(rng() % 256) - 128;
      const std::uint32_t n = 1 + rng() % static_cast<std::uint32_t>(128 - min_value);
      owned.push_back(test::random_table(rng, min_value, n, (rng() & 1u) != 0));
    }
    const CodingTables tables = test::make_tables(owned);
    const std::size_t size = rng() % 500;
    std::vector<std::int8_t> values(size);
    std::vector<std::uint8_t> index(size);
    for (std::size_t i = 0; i < size; ++i) {
      index[i] = static_cast<std::uint8_t>(rng() % count);
      const OwnedTable& t = owned[index[i]];
      const auto n = static_cast<std::uint32_t>(t.freq.size() - 1);
      values[i] = static_cast<std::int8_t>(
          rng() % 8 == 0 ? static_cast<std::int32_t>(rng() % 256) - 128
                         : t.min_value + static_cast<std::int32_t>(rng() % n));
    }
    std::vector<std::uint8_t> stream(max_encoded_bytes(size));
    const EncodeResult enc = rans_encode_indexed(values, index, tables, stream);
    ASSERT_EQ(enc.error, Error::kOk);
    std::vector<std::int8_t> decoded(size);
    const DecodeResult dec =
        rans_decode_indexed(std::span(stream).first(enc.bytes), index, tables, decoded);
    ASSERT_EQ(dec.error, Error::kOk) << to_string(dec.error) << " trial " << trial;
    ASSERT_EQ(decoded, values) << "trial " << trial;
  }
}

// table_index[i] = i % channels is the v1 stream.
TEST(RansIndexed, ChannelIndices_GiveTheV1Stream) {
  test::Rng rng(1617);
  std::vector<OwnedTable> owned;
  for (int c = 0; c < 5; ++c) owned.push_back(test::random_table(rng, -4 + c, 9, true));
  const CodingTables tables = test::make_tables(owned);
  std::vector<std::int8_t> values(5 * 40);
  std::vector<std::uint8_t> index(values.size());
  for (std::size_t i = 0; i < values.size(); ++i) {
    values[i] = static_cast<std::int8_t>(static_cast<std::int32_t>(rng() % 24) - 12);
    index[i] = static_cast<std::uint8_t>(i % 5);
  }
  std::vector<std::uint8_t> v1(max_encoded_bytes(values.size()));
  std::vector<std::uint8_t> v2(v1.size());
  const EncodeResult a = rans_encode(values, tables, v1);
  const EncodeResult b = rans_encode_indexed(values, index, tables, v2);
  ASSERT_EQ(a.error, Error::kOk);
  ASSERT_EQ(b.error, Error::kOk);
  ASSERT_EQ(a.bytes, b.bytes);
  EXPECT_TRUE(
      std::equal(v1.begin(), v1.begin() + static_cast<std::ptrdiff_t>(a.bytes), v2.begin()));
}

TEST(RansIndexed, Refuses_BadIndicesAndCounts) {
  const std::vector<OwnedTable> owned = {{0, {32768, 32768}}, {-1, {20000, 20000, 25536}}};
  const CodingTables tables = test::make_tables(owned);
  const std::vector<std::int8_t> values = {0, -1, 5, 0};
  std::vector<std::uint8_t> index = {0, 1, 1, 0};
  std::vector<std::uint8_t> stream(max_encoded_bytes(values.size()));
  const EncodeResult enc = rans_encode_indexed(values, index, tables, stream);
  ASSERT_EQ(enc.error, Error::kOk);
  const std::span<const std::uint8_t> s = std::span(stream).first(enc.bytes);
  std::vector<std::int8_t> out(values.size());

  EXPECT_EQ(rans_encode_indexed(values, std::span(index).first(3), tables, stream).error,
            Error::kIndexCountMismatch);
  EXPECT_EQ(rans_decode_indexed(s, std::span(index).first(3), tables, out).error,
            Error::kIndexCountMismatch);
  CodingTables none;
  EXPECT_EQ(rans_encode_indexed(values, index, none, stream).error, Error::kNoChannels);
  EXPECT_EQ(rans_decode_indexed(s, index, none, out).error, Error::kNoChannels);

  std::vector<std::uint8_t> bad = index;
  bad[2] = 2;  // = the table count
  std::vector<std::uint8_t> scratch(stream.size());
  EXPECT_EQ(rans_encode_indexed(values, bad, tables, scratch).error, Error::kTableIndexRange);
  const DecodeResult d = rans_decode_indexed(s, bad, tables, out);
  EXPECT_EQ(d.error, Error::kTableIndexRange);
  EXPECT_EQ(d.values_decoded, 2u);
  bad[2] = 255;
  EXPECT_EQ(rans_decode_indexed(s, bad, tables, out).error, Error::kTableIndexRange);

  std::vector<std::uint8_t> small(enc.bytes - 2);
  EXPECT_EQ(rans_encode_indexed(values, index, tables, small).error, Error::kOutputTooSmall);
  EXPECT_EQ(rans_decode_indexed(s.first(s.size() - 1), index, tables, out).error,
            Error::kStreamOddLength);
  EXPECT_EQ(rans_decode_indexed(s.first(s.size() - 2), index, tables, out).error,
            Error::kStreamTruncated);
  std::vector<std::uint8_t> longer(s.begin(), s.end());
  longer.push_back(0);
  longer.push_back(0);
  EXPECT_EQ(rans_decode_indexed(longer, index, tables, out).error, Error::kStreamTrailingBytes);
  EXPECT_EQ(rans_decode_indexed(s, index, tables, out).error, Error::kOk);
  EXPECT_EQ(out, values);
}

// Every single-bit flip of the golden stream is refused or decodes to other values; never a read
// or write out of bounds (ASan in the dev preset).
TEST(RansIndexedGolden, FlippedBits_AreRefusedOrChangeTheValues) {
  const CodingTables tables = test::make_tables(read_tables());
  const std::vector<std::int8_t> values = as_int8(read_file("values.bin"));
  const std::vector<std::uint8_t> index = read_file("indices.bin");
  const std::vector<std::uint8_t> stream = read_file("stream.bin");
  std::vector<std::int8_t> out(values.size());
  std::size_t refused = 0;
  for (std::size_t byte = 0; byte < stream.size(); byte += 7) {
    std::vector<std::uint8_t> bad = stream;
    bad[byte] = static_cast<std::uint8_t>(bad[byte] ^ (1u << (byte % 8)));
    const DecodeResult r = rans_decode_indexed(bad, index, tables, out);
    if (r.error != Error::kOk) {
      ++refused;
      EXPECT_LE(r.values_decoded, out.size());
    } else {
      EXPECT_NE(out, values) << "byte " << byte;
    }
  }
  EXPECT_GT(refused, 0u);
}

}  // namespace
}  // namespace edgegrasp::entropy
