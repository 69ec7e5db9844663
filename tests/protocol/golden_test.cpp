// The C++ encoder and parser against frames written from SPEC.md by an independent Python
// implementation (protocol/golden/make_golden.py).
#include <gtest/gtest.h>

#include "edgegrasp/protocol/encoder.hpp"
#include "edgegrasp/protocol/parser.hpp"
#include "hex.hpp"
#include "sample_messages.hpp"

namespace ep = edgegrasp::protocol;
using ep::testing::golden_messages;
using ep::testing::golden_path;
using ep::testing::read_hex_file;

TEST(ProtocolGolden, Encode_MatchesGoldenBytesExactly) {
  const auto cases = golden_messages();
  ASSERT_EQ(cases.size(), 12u);
  for (const auto& [stem, envelope] : cases) {
    const auto want = read_hex_file(golden_path(stem));
    EXPECT_EQ(ep::encode(envelope), want) << stem;
  }
}

TEST(ProtocolGolden, Parse_GoldenBytesGiveTheMessage) {
  for (const auto& [stem, envelope] : golden_messages()) {
    const auto bytes = read_hex_file(golden_path(stem));
    ep::Parser parser;
    std::span<const std::uint8_t> in(bytes);
    const auto ev = parser.next(in);
    ASSERT_EQ(ev.kind, ep::ParseEvent::Kind::kMessage) << stem << ": " << ev.detail;
    EXPECT_TRUE(in.empty()) << stem;
    EXPECT_EQ(ep::to_owned(parser.message()), envelope) << stem;
  }
}

TEST(ProtocolGolden, HeaderLayout_IsLittleEndianWithMagicFirst) {
  const auto bytes = read_hex_file(golden_path("ping"));
  ASSERT_EQ(bytes.size(), 24u + 8u);
  EXPECT_EQ(bytes[0], 'E');
  EXPECT_EQ(bytes[3], 'P');
  EXPECT_EQ(bytes[4], 1);    // framing version
  EXPECT_EQ(bytes[5], 5);    // PING
  EXPECT_EQ(bytes[8], 7);    // seq 7, low byte first
  EXPECT_EQ(bytes[12], 8);   // payload length 8
  EXPECT_EQ(bytes[24], 42);  // sent_us = 42, low byte first
}
