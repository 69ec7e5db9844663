#include "edgegrasp/protocol/parser.hpp"

#include <gtest/gtest.h>

#include <cstring>

#include "edgegrasp/protocol/crc32c.hpp"
#include "edgegrasp/protocol/encoder.hpp"
#include "edgegrasp/test_support/latent_frame.hpp"
#include "sample_messages.hpp"

namespace ep = edgegrasp::protocol;
using Kind = ep::ParseEvent::Kind;

namespace {

// Feeds `stream` in the given chunk sizes (cycled) and collects every message; fails the test on
// a parse error.
std::vector<ep::Envelope> parse_chunked(const std::vector<std::uint8_t>& stream,
                                        const std::vector<std::size_t>& chunk_sizes,
                                        ep::Limits limits = {ep::kMaxPayloadCeiling}) {
  ep::Parser parser(limits);
  std::vector<ep::Envelope> out;
  std::size_t pos = 0, k = 0;
  while (pos < stream.size()) {
    const std::size_t n = std::min(chunk_sizes[k++ % chunk_sizes.size()], stream.size() - pos);
    std::span<const std::uint8_t> in(stream.data() + pos, n);
    pos += n;
    for (;;) {
      auto ev = parser.next(in);
      if (ev.kind == Kind::kNeedMore) break;
      EXPECT_EQ(ev.kind, Kind::kMessage) << ev.detail;
      if (ev.kind != Kind::kMessage) return out;
      out.push_back(ep::to_owned(parser.message()));
    }
  }
  EXPECT_EQ(parser.buffered(), 0u);
  return out;
}

std::vector<std::uint8_t> header_with_length(std::uint32_t length) {
  ep::Header h;
  h.type = static_cast<std::uint8_t>(ep::MessageType::kFrame);
  h.seq = 1;
  h.payload_length = length;
  std::vector<std::uint8_t> b(ep::kHeaderSize);
  ep::write_header(h, std::span<std::uint8_t, ep::kHeaderSize>(b.data(), ep::kHeaderSize));
  return b;
}

}  // namespace

// Given a long stream of random valid messages, when fed in random chunks (1..97 bytes), byte by
// byte, or whole, then the same messages come out in order.
TEST(ProtocolParser, AnyChunking_GivesTheSameMessages) {
  std::mt19937 rng(3);
  std::vector<ep::Envelope> sent;
  std::vector<std::uint8_t> stream;
  for (std::uint32_t seq = 1; seq <= 600; ++seq) {
    sent.push_back(ep::testing::random_message(rng, seq));
    ep::encode(sent.back(), stream);
  }
  std::vector<std::size_t> random_chunks(257);
  for (auto& c : random_chunks) c = 1 + rng() % 97;
  EXPECT_EQ(parse_chunked(stream, random_chunks), sent);
  EXPECT_EQ(parse_chunked(stream, {1}), sent);
  EXPECT_EQ(parse_chunked(stream, {stream.size()}), sent);
  EXPECT_EQ(parse_chunked(stream, {23, 24, 25}), sent);  // around the header size
}

TEST(ProtocolParser, PartialFrame_AsksForMoreAndKeepsNothingExtra) {
  const auto bytes = ep::encode(ep::Envelope{5, ep::Ping{99}});
  ep::Parser parser;
  std::span<const std::uint8_t> in(bytes.data(), bytes.size() - 1);
  EXPECT_EQ(parser.next(in).kind, Kind::kNeedMore);
  EXPECT_TRUE(in.empty());
  EXPECT_EQ(parser.buffered(), bytes.size() - 1);
  std::span<const std::uint8_t> last(bytes.data() + bytes.size() - 1, 1);
  ASSERT_EQ(parser.next(last).kind, Kind::kMessage);
  EXPECT_EQ(std::get<ep::Ping>(parser.message().message).sent_us, 99u);
}

// Given a header announcing more than the limit, when its 24 bytes arrive, then the parser
// refuses it at once and has buffered nothing of the payload (no allocation to the lie).
TEST(ProtocolParser, OversizedLength_RefusedBeforeAnyPayloadIsBuffered) {
  const auto header = header_with_length(ep::kMaxPayloadCeiling + 1);
  ep::Parser parser(ep::Limits{1024});
  std::span<const std::uint8_t> in(header);
  const auto ev = parser.next(in);
  EXPECT_EQ(ev.kind, Kind::kError);
  EXPECT_EQ(ev.error, ep::ErrorCode::kTooLarge);
  EXPECT_EQ(parser.buffered(), 0u);
  EXPECT_TRUE(parser.failed());
}

TEST(ProtocolParser, ConfiguredLimit_AppliesAndIsCappedAtTheCeiling) {
  const auto header = header_with_length(2048);
  ep::Parser small(ep::Limits{1024});
  std::span<const std::uint8_t> in(header);
  EXPECT_EQ(small.next(in).error, ep::ErrorCode::kTooLarge);

  ep::Parser relaxed(ep::Limits{1024});
  relaxed.set_max_payload(4096);
  std::span<const std::uint8_t> in2(header);
  EXPECT_EQ(relaxed.next(in2).kind, Kind::kNeedMore);  // accepted header, waits for payload

  ep::Parser capped;
  capped.set_max_payload(0xFFFFFFFFu);
  const auto huge = header_with_length(ep::kMaxPayloadCeiling + 1);
  std::span<const std::uint8_t> in3(huge);
  EXPECT_EQ(capped.next(in3).error, ep::ErrorCode::kTooLarge);
}

TEST(ProtocolParser, AfterAnError_TheParserStaysFailed) {
  auto bytes = ep::encode(ep::Envelope{1, ep::Ping{1}});
  bytes[0] = 'Z';
  ep::Parser parser;
  std::span<const std::uint8_t> in(bytes);
  EXPECT_EQ(parser.next(in).error, ep::ErrorCode::kBadMagic);
  const auto good = ep::encode(ep::Envelope{2, ep::Ping{2}});
  std::span<const std::uint8_t> in2(good);
  EXPECT_EQ(parser.next(in2).kind, Kind::kError);
}

TEST(ProtocolParser, UnknownTypeAndFlags_AreRefusedFromTheHeader) {
  for (auto [type, flags, want] :
       {std::tuple{std::uint8_t{0}, std::uint16_t{0}, ep::ErrorCode::kBadType},
        std::tuple{std::uint8_t{9}, std::uint16_t{0}, ep::ErrorCode::kBadType},
        std::tuple{std::uint8_t{5}, std::uint16_t{1}, ep::ErrorCode::kBadFlags}}) {
    ep::Header h;
    h.type = type;
    h.flags = flags;
    std::vector<std::uint8_t> b(ep::kHeaderSize);
    ep::write_header(h, std::span<std::uint8_t, ep::kHeaderSize>(b.data(), ep::kHeaderSize));
    ep::Parser parser;
    std::span<const std::uint8_t> in(b);
    EXPECT_EQ(parser.next(in).error, want) << int(type) << "/" << flags;
  }
}

// Given a frame whose payload CRC is right but whose fields are wrong (a hand-built RAW frame
// with a short image), when parsed, then it is a bad field, not a crash.
TEST(ProtocolParser, ValidCrcBadFields_IsBadField) {
  std::vector<std::uint8_t> payload(32 + 5, 0);
  payload[8] = 3;  // RAW
  const std::uint16_t dims[5] = {3, 2, 2, 2, 2};
  std::memcpy(payload.data() + 10, dims, sizeof dims);
  const float scale = 1.0f;
  std::memcpy(payload.data() + 20, &scale, 4);
  const std::uint32_t n = 5;
  std::memcpy(payload.data() + 28, &n, 4);
  ep::Header h;
  h.type = static_cast<std::uint8_t>(ep::MessageType::kFrame);
  h.seq = 1;
  h.payload_length = static_cast<std::uint32_t>(payload.size());
  h.payload_crc = ep::crc32c(payload);
  std::vector<std::uint8_t> b(ep::kHeaderSize);
  ep::write_header(h, std::span<std::uint8_t, ep::kHeaderSize>(b.data(), ep::kHeaderSize));
  b.insert(b.end(), payload.begin(), payload.end());
  ep::Parser parser;
  std::span<const std::uint8_t> in(b);
  const auto ev = parser.next(in);
  EXPECT_EQ(ev.error, ep::ErrorCode::kBadField);
  EXPECT_NE(ev.detail.find("RAW"), std::string::npos) << ev.detail;
}

namespace {
ep::Frame sample_frame(std::size_t data_bytes) {
  std::vector<std::uint8_t> data(data_bytes);
  for (std::size_t i = 0; i < data_bytes; ++i) data[i] = static_cast<std::uint8_t>(i * 7);
  return edgegrasp::test_support::latent_frame(std::move(data));
}
bool points_into(std::span<const std::uint8_t> part, std::span<const std::uint8_t> whole) {
  return !part.empty() && part.data() >= whole.data() &&
         part.data() + part.size() <= whole.data() + whole.size();
}
}  // namespace

// Given a FRAME that arrives whole in one call, its data is a view of the bytes fed: the parser
// copies nothing.
TEST(ProtocolParser, WholeFrameInOneCall_DataViewsTheBytesFed) {
  const auto f = sample_frame(1200);
  const auto bytes = ep::encode(ep::Envelope{3, f});
  ep::Parser parser;
  std::span<const std::uint8_t> in(bytes);
  ASSERT_EQ(parser.next(in).kind, Kind::kMessage);
  const auto& view = std::get<ep::FrameView>(parser.message().message);
  EXPECT_TRUE(points_into(view.data, bytes));
  EXPECT_EQ(ep::to_owned(view), f);
  EXPECT_EQ(parser.buffered(), 0u);
}

// Given a FRAME split over two calls, the data is gathered once into the parser's buffer (not a
// view of either chunk), equals what was sent, and the next frame parses after it.
TEST(ProtocolParser, FrameAcrossCalls_GatheredOnceIntoTheParsersBuffer) {
  const auto f = sample_frame(5000);
  auto bytes = ep::encode(ep::Envelope{3, f});
  ep::encode(ep::Envelope{4, ep::Ping{8}}, bytes);
  ep::Parser parser;
  const std::vector<std::uint8_t> first(bytes.begin(), bytes.begin() + 100);
  const std::vector<std::uint8_t> second(bytes.begin() + 100, bytes.end());
  std::span<const std::uint8_t> a(first);
  ASSERT_EQ(parser.next(a).kind, Kind::kNeedMore);
  std::span<const std::uint8_t> b(second);
  ASSERT_EQ(parser.next(b).kind, Kind::kMessage);
  const auto& view = std::get<ep::FrameView>(parser.message().message);
  EXPECT_FALSE(points_into(view.data, first));
  EXPECT_FALSE(points_into(view.data, second));
  EXPECT_EQ(ep::to_owned(view), f);
  EXPECT_EQ(parser.message().seq, 3u);
  ASSERT_EQ(parser.next(b).kind, Kind::kMessage);
  EXPECT_EQ(std::get<ep::Ping>(parser.message().message).sent_us, 8u);
  EXPECT_TRUE(b.empty());
}

// Given GRASPS, HELLO and ERROR, the views carry every field and own() back to what was sent.
TEST(ProtocolParser, Views_OwnBackToTheMessagesSent) {
  ep::Grasps g;
  g.frame_seq = 9;
  g.detect_us = 12;
  g.grasps.resize(3, ep::Grasp{10, 11, 20, 10, 0.25f, 0.5f, {0, 0, 30, 30}, 2});
  ep::Hello h;
  h.device_id = "arm-01";
  h.schemes = ep::scheme_bit(ep::Scheme::kRaw);
  const ep::Error e{ep::ErrorCode::kTimeout, "idle"};
  std::vector<std::uint8_t> bytes;
  for (const ep::Message& m : {ep::Message{g}, ep::Message{h}, ep::Message{e}}) {
    ep::encode(ep::Envelope{static_cast<std::uint32_t>(bytes.size() + 1), m}, bytes);
  }
  const auto got = parse_chunked(bytes, {7});
  ASSERT_EQ(got.size(), 3u);
  EXPECT_EQ(got[0].message, ep::Message{g});
  EXPECT_EQ(got[1].message, ep::Message{h});
  EXPECT_EQ(got[2].message, ep::Message{e});
}

// Given a view of an owning FRAME, encoding it into a caller-sized buffer gives the same bytes
// as the owning encoder; a buffer of another size is refused untouched.
TEST(ProtocolEncoder, ViewIntoCallerBuffer_SameBytesAsTheOwningEncoder) {
  const auto f = sample_frame(334);
  const auto want = ep::encode(ep::Envelope{5, f});
  const ep::Message owned{f};
  const ep::EnvelopeView v{5, ep::view(owned)};
  ASSERT_EQ(ep::encoded_size(v.message), want.size());
  std::vector<std::uint8_t> out(want.size());
  ep::encode(v, std::span<std::uint8_t>(out));
  EXPECT_EQ(out, want);
  std::vector<std::uint8_t> short_buffer(want.size() - 1, 0xAA);
  EXPECT_THROW(ep::encode(v, std::span<std::uint8_t>(short_buffer)), std::invalid_argument);
  EXPECT_EQ(short_buffer, std::vector<std::uint8_t>(want.size() - 1, 0xAA));
}
