// Every single-byte corruption of every golden frame is rejected with a reason or parsed as another
// valid frame (never a crash, never an out-of-bounds read: the dev preset runs this under ASan).
#include <gtest/gtest.h>

#include "edgegrasp/protocol/parser.hpp"
#include "edgegrasp/protocol/payload.hpp"
#include "hex.hpp"
#include "sample_messages.hpp"

namespace ep = edgegrasp::protocol;

namespace {
struct Outcome {
  std::size_t rejected = 0, parsed_other = 0, need_more = 0;
};
}  // namespace

// Given each golden frame, when each byte is replaced by each of its 255 other values, then the
// parser reports an error (with a check named) or a complete valid message; it never hangs on the
// bytes it has been given beyond asking for more.
TEST(ProtocolCorruption, EverySingleByteChange_IsRejectedOrParsesValid) {
  Outcome total;
  for (const auto& [stem, envelope] : ep::testing::golden_messages()) {
    const auto good = ep::testing::read_hex_file(ep::testing::golden_path(stem));
    for (std::size_t pos = 0; pos < good.size(); ++pos) {
      for (int delta = 1; delta < 256; ++delta) {
        auto bad = good;
        bad[pos] = static_cast<std::uint8_t>(bad[pos] + delta);
        ep::Parser parser;
        std::span<const std::uint8_t> in(bad);
        const auto ev = parser.next(in);
        switch (ev.kind) {
          case ep::ParseEvent::Kind::kError:
            ASSERT_NE(ev.error, ep::ErrorCode::kOk);
            ASSERT_FALSE(ev.detail.empty());
            ASSERT_TRUE(parser.failed());
            ++total.rejected;
            break;
          case ep::ParseEvent::Kind::kMessage:
            ASSERT_TRUE(ep::validate(parser.message().message)) << stem << " @" << pos;
            ++total.parsed_other;
            break;
          case ep::ParseEvent::Kind::kNeedMore:
            // Only a corrupted length field can make the parser wait for more payload.
            ASSERT_GE(pos, 12u) << stem;
            ASSERT_LT(pos, 16u) << stem;
            ++total.need_more;
            break;
        }
      }
    }
  }
  // The header CRC covers the length, so even a changed length is caught at once: with two
  // CRCs, every single-byte change of these frames is an error.
  EXPECT_EQ(total.parsed_other, 0u);
  EXPECT_EQ(total.need_more, 0u);
  EXPECT_GT(total.rejected, 100000u);
}

TEST(ProtocolCorruption, ErrorKind_NamesTheFirstFailingCheck) {
  const auto good = ep::testing::read_hex_file(ep::testing::golden_path("ping"));
  const auto first_error = [](std::vector<std::uint8_t> b) {
    ep::Parser p;
    std::span<const std::uint8_t> in(b);
    return p.next(in).error;
  };
  auto b = good;
  b[0] = 'X';
  EXPECT_EQ(first_error(b), ep::ErrorCode::kBadMagic);
  b = good;
  b[4] = 2;
  EXPECT_EQ(first_error(b), ep::ErrorCode::kUnsupportedVersion);
  b = good;
  b[8] ^= 1;  // seq, covered by the header CRC
  EXPECT_EQ(first_error(b), ep::ErrorCode::kBadHeaderCrc);
  b = good;
  b[24] ^= 1;  // payload
  EXPECT_EQ(first_error(b), ep::ErrorCode::kBadPayloadCrc);
}
