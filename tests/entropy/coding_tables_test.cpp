#include "edgegrasp/entropy/coding_tables.hpp"

#include <gtest/gtest.h>

#include <vector>

namespace edgegrasp::entropy {
namespace {

TEST(CodingTables, Accepts_ValidTableAndBuildsCumulative) {
  const std::vector<std::uint16_t> f = {1000, 64000, 536};
  CodingTables t;
  const ChannelTableView views[] = {{-3, f}};
  ASSERT_EQ(t.assign(views).error, Error::kOk);
  ASSERT_EQ(t.channels(), 1u);
  EXPECT_EQ(t.channel(0).n, 2u);
  EXPECT_EQ(t.channel(0).min_value, -3);
  ASSERT_EQ(t.cum().size(), 4u);
  EXPECT_EQ(t.cum()[0], 0u);
  EXPECT_EQ(t.cum()[1], 1000u);
  EXPECT_EQ(t.cum()[2], 65000u);
  EXPECT_EQ(t.cum()[3], 65536u);
}

TEST(CodingTables, Refuses_EachBrokenRuleWithItsOwnError) {
  const std::vector<std::uint16_t> ok = {32768, 32768};
  const std::vector<std::uint16_t> zero = {0, 65535, 1};
  const std::vector<std::uint16_t> sum_low = {32768, 32767};
  const std::vector<std::uint16_t> sum_high = {65535, 2};
  const std::vector<std::uint16_t> only_escape = {65535};
  const std::vector<std::uint16_t> none = {};
  EXPECT_EQ(validate_channel_table({0, ok}), Error::kOk);
  EXPECT_EQ(validate_channel_table({0, zero}), Error::kTableZeroFrequency);
  EXPECT_EQ(validate_channel_table({0, sum_low}), Error::kTableSum);
  EXPECT_EQ(validate_channel_table({0, sum_high}), Error::kTableSum);
  EXPECT_EQ(validate_channel_table({0, only_escape}), Error::kTableEmpty);
  EXPECT_EQ(validate_channel_table({0, none}), Error::kTableSize);
  EXPECT_EQ(validate_channel_table({127, ok}), Error::kOk);  // one value: 127
  EXPECT_EQ(validate_channel_table({128, ok}), Error::kTableRange);
  EXPECT_EQ(validate_channel_table({-129, ok}), Error::kTableRange);
  const std::vector<std::uint16_t> three(3, 0);
  std::vector<std::uint16_t> two_plus_escape = {21845, 21845, 21846};
  EXPECT_EQ(validate_channel_table({126, two_plus_escape}), Error::kOk);          // 126, 127
  EXPECT_EQ(validate_channel_table({127, two_plus_escape}), Error::kTableRange);  // 128
}

TEST(CodingTables, Accepts_FullInt8RangeOf256Symbols) {
  // n = 256 from -128: 257 frequencies, 255 of them 255 and two of 256... sum 65 536.
  std::vector<std::uint16_t> f(257, 255);
  std::uint32_t sum = 257u * 255u;  // 65 535
  f[0] = static_cast<std::uint16_t>(f[0] + (65536u - sum));
  EXPECT_EQ(validate_channel_table({-128, f}), Error::kOk);
  f.push_back(1);
  EXPECT_NE(validate_channel_table({-128, f}), Error::kOk);
}

TEST(CodingTables, Assign_NamesTheBadChannelAndKeepsOldContents) {
  const std::vector<std::uint16_t> ok = {32768, 32768};
  const std::vector<std::uint16_t> bad = {32768, 32767};
  CodingTables t;
  const ChannelTableView first[] = {{5, ok}};
  ASSERT_EQ(t.assign(first).error, Error::kOk);
  const ChannelTableView views[] = {{0, ok}, {0, ok}, {0, bad}};
  const TableStatus st = t.assign(views);
  EXPECT_EQ(st.error, Error::kTableSum);
  EXPECT_EQ(st.channel, 2u);
  ASSERT_EQ(t.channels(), 1u);
  EXPECT_EQ(t.channel(0).min_value, 5);
  EXPECT_EQ(t.assign({}).error, Error::kNoChannels);
  std::vector<ChannelTableView> many(kMaxChannels + 1, ChannelTableView{0, ok});
  EXPECT_EQ(t.assign(many).error, Error::kTooManyChannels);
}

TEST(EntropyError, ToString_IsDistinctForEveryValue) {
  std::vector<std::string_view> names;
  for (int e = 0; e <= static_cast<int>(Error::kStreamBadFinalState); ++e) {
    names.push_back(to_string(static_cast<Error>(e)));
  }
  for (std::size_t i = 0; i < names.size(); ++i) {
    for (std::size_t j = i + 1; j < names.size(); ++j) EXPECT_NE(names[i], names[j]);
  }
}

}  // namespace
}  // namespace edgegrasp::entropy
