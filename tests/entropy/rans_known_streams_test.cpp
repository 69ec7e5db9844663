// Streams worked out by hand from models/FORMAT.md section 3 (the arithmetic is in each comment).
#include <gtest/gtest.h>

#include <array>
#include <vector>

#include "edgegrasp/entropy/rans_decoder.hpp"
#include "edgegrasp/entropy/rans_encoder.hpp"

namespace edgegrasp::entropy {
namespace {

CodingTables one_channel(std::int32_t min_value, const std::vector<std::uint16_t>& f) {
  CodingTables t;
  const ChannelTableView v[] = {{min_value, f}};
  EXPECT_EQ(t.assign(v).error, Error::kOk);
  return t;
}

std::vector<std::uint8_t> encode(const std::vector<std::int8_t>& values, const CodingTables& t) {
  std::vector<std::uint8_t> out(max_encoded_bytes(values.size()));
  const EncodeResult r = rans_encode(values, t, out);
  EXPECT_EQ(r.error, Error::kOk);
  out.resize(r.bytes);
  return out;
}

std::vector<std::int8_t> decode(const std::vector<std::uint8_t>& s, const CodingTables& t,
                                std::size_t n) {
  std::vector<std::int8_t> out(n);
  EXPECT_EQ(rans_decode(s, t, out).error, Error::kOk);
  return out;
}

// Table {0: 32768, escape: 32768}. Encode [0]: x = 2^16, f = 32768, x_max = 2^31 > x, so
// x = ((65536 / 32768) << 16) + 0 + 0 = 0x00020000. Emit 0x0000 then 0x0002; reversed and
// little-endian: 02 00 00 00.
TEST(RansKnownStream, SingleInRangeValue) {
  const CodingTables t = one_channel(0, {32768, 32768});
  const std::vector<std::uint8_t> expected = {0x02, 0x00, 0x00, 0x00};
  EXPECT_EQ(encode({0}, t), expected);
  EXPECT_EQ(decode(expected, t, 1), (std::vector<std::int8_t>{0}));
}

// Same table, value 5 escapes: forward list esc(32768, 32768), hi nibble (0, 4096),
// lo nibble (5 << 12 = 20480, 4096). Backwards from x = 65536:
//   lo:  (65536 / 4096 = 16) << 16 + 0 + 20480           = 0x00105000
//   hi:  (0x105000 / 4096 = 261) << 16 + 0 + 0           = 0x01050000
//   esc: (0x1050000 / 32768 = 522) << 16 + 0 + 32768     = 0x020A8000
// No renormalization (all below their x_max); emit 0x8000, 0x020A -> 0A 02 00 80.
TEST(RansKnownStream, EscapedValueIsTwoNibblesHighFirst) {
  const CodingTables t = one_channel(0, {32768, 32768});
  const std::vector<std::uint8_t> expected = {0x0A, 0x02, 0x00, 0x80};
  EXPECT_EQ(encode({5}, t), expected);
  EXPECT_EQ(decode(expected, t, 1), (std::vector<std::int8_t>{5}));
}

// Table {0: 1, 1: 65534, escape: 1}, values [1, 0]. Backwards:
//   0 (cum 0, f 1): x_max = 65536 <= x, emit 0x0000, x = 1; x = (1 << 16) + 0 + 0 = 65536
//   1 (cum 1, f 65534): x = (1 << 16) + (65536 % 65534 = 2) + 1 = 0x00010003
// Emit 0x0003, 0x0001. Emitted [0000, 0003, 0001] reversed: 01 00 03 00 00 00.
TEST(RansKnownStream, RenormalizesOnARareSymbol) {
  const CodingTables t = one_channel(0, {1, 65534, 1});
  const std::vector<std::uint8_t> expected = {0x01, 0x00, 0x03, 0x00, 0x00, 0x00};
  EXPECT_EQ(encode({1, 0}, t), expected);
  EXPECT_EQ(decode(expected, t, 2), (std::vector<std::int8_t>{1, 0}));
}

// An empty latent is the bare initial state: 2^16 -> words 0x0001, 0x0000.
TEST(RansKnownStream, EmptyInputIsTheInitialState) {
  const CodingTables t = one_channel(0, {32768, 32768});
  const std::vector<std::uint8_t> expected = {0x01, 0x00, 0x00, 0x00};
  EXPECT_EQ(encode({}, t), expected);
  std::vector<std::int8_t> none;
  EXPECT_EQ(rans_decode(expected, t, none).error, Error::kOk);
}

// Two channels alternate by index: channel 0 has {-1, 0}, channel 1 has {7}; value 7 on
// channel 0 escapes and -1 on channel 1 escapes.
TEST(RansKnownStream, ChannelsAlternateInRasterOrder) {
  CodingTables t;
  const std::vector<std::uint16_t> f0 = {30000, 30000, 5536};
  const std::vector<std::uint16_t> f1 = {60000, 5536};
  const ChannelTableView v[] = {{-1, f0}, {7, f1}};
  ASSERT_EQ(t.assign(v).error, Error::kOk);
  const std::vector<std::int8_t> values = {-1, 7, 0, 7, 7, -1, -128, 127};
  const std::vector<std::uint8_t> s = encode(values, t);
  EXPECT_EQ(decode(s, t, values.size()), values);
  std::vector<std::int8_t> odd(3);
  EXPECT_EQ(rans_decode(s, t, odd).error, Error::kSymbolCountMismatch);
  std::vector<std::uint8_t> buf(64);
  EXPECT_EQ(rans_encode(std::span(values).first(3), t, buf).error, Error::kSymbolCountMismatch);
}

TEST(RansEncoder, Refuses_AnOutputBufferTooSmall) {
  const CodingTables t = one_channel(0, {32768, 32768});
  const std::vector<std::int8_t> values = {5, 5, 5, 0, 0};
  std::vector<std::uint8_t> out(max_encoded_bytes(values.size()));
  const EncodeResult full = rans_encode(values, t, out);
  ASSERT_EQ(full.error, Error::kOk);
  std::vector<std::uint8_t> exact(full.bytes);
  EXPECT_EQ(rans_encode(values, t, exact).error, Error::kOk);
  EXPECT_TRUE(std::equal(exact.begin(), exact.end(), out.begin()));
  std::vector<std::uint8_t> small(full.bytes - 2);
  EXPECT_EQ(rans_encode(values, t, small).error, Error::kOutputTooSmall);
  CodingTables none;
  EXPECT_EQ(rans_encode(values, none, out).error, Error::kNoChannels);
}

}  // namespace
}  // namespace edgegrasp::entropy
