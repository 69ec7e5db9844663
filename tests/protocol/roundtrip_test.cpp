#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <set>
#include <stdexcept>

#include "edgegrasp/protocol/encoder.hpp"
#include "edgegrasp/protocol/parser.hpp"
#include "edgegrasp/protocol/payload.hpp"
#include "sample_messages.hpp"

namespace ep = edgegrasp::protocol;

namespace {
ep::Envelope round_trip(const ep::Envelope& e) {
  const auto bytes = ep::encode(e);
  ep::Parser parser(ep::Limits{ep::kMaxPayloadCeiling});
  std::span<const std::uint8_t> in(bytes);
  const auto ev = parser.next(in);
  EXPECT_EQ(ev.kind, ep::ParseEvent::Kind::kMessage) << ev.detail;
  EXPECT_TRUE(in.empty());
  return ep::to_owned(parser.message());
}
ep::Hello valid_hello() {
  ep::Hello h;
  h.device_id = "arm-01";
  h.model_id = 9;
  h.schemes = ep::scheme_bit(ep::Scheme::kLatent);
  h.latent_channels = 8;
  h.downsample = 8;
  return h;
}
}  // namespace

TEST(ProtocolRoundTrip, EveryGoldenMessage_ComesBackEqual) {
  for (const auto& [stem, e] : ep::testing::golden_messages()) EXPECT_EQ(round_trip(e), e) << stem;
}

TEST(ProtocolRoundTrip, RandomMessages_ComeBackEqual) {
  std::mt19937 rng(11);
  for (std::uint32_t seq = 1; seq <= 2000; ++seq) {
    const auto e = ep::testing::random_message(rng, seq);
    ASSERT_EQ(round_trip(e), e) << "seq " << seq;
  }
}

TEST(ProtocolRoundTrip, LargestFrame_AtTheCeiling) {
  ep::Frame f;
  f.scheme = ep::Scheme::kLatent;
  f.channels = f.height = f.width = f.image_height = f.image_width = 1;
  f.scale = 1.0f;
  // payload = 32 bytes of fields + data; fill up to exactly 16 MiB.
  f.data.assign(ep::kMaxPayloadCeiling - 32, 0xAB);
  const ep::Envelope e{1, f};
  EXPECT_EQ(round_trip(e), e);
  f.data.resize(f.data.size() + 2);
  EXPECT_THROW(ep::encode(ep::Envelope{1, f}), std::invalid_argument);
}

// Given messages that break one field rule each, when encoded, then the encoder refuses them,
// so a sender never puts a frame on the wire that a receiver would reject.
TEST(ProtocolValidate, InvalidMessages_AreRefusedByTheEncoder) {
  std::vector<ep::Message> bad;
  auto h = valid_hello();
  h.device_id = "has space";
  bad.emplace_back(h);
  h = valid_hello();
  h.device_id = std::string(65, 'a');
  bad.emplace_back(h);
  h = valid_hello();
  h.model_id = 0;  // LATENT offered without a model
  bad.emplace_back(h);
  h = valid_hello();
  h.schemes = 1u << 7;
  bad.emplace_back(h);
  h = valid_hello();
  h.version_min = 2;
  h.version_max = 1;
  bad.emplace_back(h);

  ep::Frame raw;
  raw.scheme = ep::Scheme::kRaw;
  raw.channels = 3;
  raw.height = raw.width = raw.image_height = raw.image_width = 2;
  raw.scale = 1.0f / 255.0f;
  raw.data.assign(11, 0);  // needs 12
  bad.emplace_back(raw);
  raw.data.assign(12, 0);
  raw.zero_point = 1;  // SPEC §5.3: 0 for every v1 scheme, not only LATENT
  bad.emplace_back(raw);
  raw.zero_point = 0;
  raw.scale = std::numeric_limits<float>::quiet_NaN();
  bad.emplace_back(raw);
  ep::Frame jpeg = raw;
  jpeg.scheme = ep::Scheme::kJpeg;
  jpeg.scale = 1.0f;
  jpeg.data = {0x00, 0x11, 0x22, 0x33};  // no SOI
  bad.emplace_back(jpeg);
  ep::Frame latent = raw;
  latent.scheme = ep::Scheme::kLatent;
  latent.scale = 1.0f;
  latent.data.assign(5, 0);  // odd length cannot be a 16-bit-word rANS stream
  bad.emplace_back(latent);

  ep::Grasps g;
  g.grasps.push_back({1, 1, 1, 1, 1.5708f, 0.5f, {}, 0});  // angle == pi/2 is outside [-pi/2, pi/2)
  bad.emplace_back(g);
  g.grasps[0].angle = 0;
  g.grasps[0].score = 1.5f;
  bad.emplace_back(g);
  g.grasps[0].score = 0.5f;
  g.grasps[0].width = std::numeric_limits<float>::infinity();
  bad.emplace_back(g);
  g.grasps[0].width = 1;
  g.grasps[0].object = {5, 5, 1, 1};
  bad.emplace_back(g);

  bad.emplace_back(ep::Error{ep::ErrorCode::kOk, "not an error"});
  bad.emplace_back(ep::Error{ep::ErrorCode::kInternal, std::string(1025, 'x')});
  bad.emplace_back(ep::Bye{static_cast<ep::ErrorCode>(999)});
  bad.emplace_back(ep::HelloAck{ep::ErrorCode::kOk, 1, 0, 0, ""});  // accepted needs a limit

  for (std::size_t i = 0; i < bad.size(); ++i) {
    EXPECT_FALSE(ep::validate(bad[i])) << "case " << i;
    EXPECT_THROW(ep::encode(ep::Envelope{1, bad[i]}), std::invalid_argument) << "case " << i;
  }
}

// Given a well-framed payload whose fields break a rule (built by hand around the encoder),
// when parsed, then the parser reports bad_field with the field's name.
TEST(ProtocolValidate, ReceiverRejectsBadFieldsInsideValidFrames) {
  std::vector<std::uint8_t> payload;
  ep::Bye bye{static_cast<ep::ErrorCode>(999)};
  ep::write_payload(bye, payload);
  ep::Message out;
  const auto check = ep::read_payload(ep::MessageType::kBye, payload, out);
  EXPECT_EQ(check.code, ep::ErrorCode::kBadField);
  EXPECT_NE(check.detail.find("bye.reason"), std::string::npos);

  payload.clear();
  ep::write_payload(ep::Ping{1}, payload);
  payload.push_back(0);  // trailing byte
  EXPECT_EQ(ep::read_payload(ep::MessageType::kPing, payload, out).code, ep::ErrorCode::kBadField);
  payload.resize(4);  // short
  EXPECT_EQ(ep::read_payload(ep::MessageType::kPing, payload, out).code, ep::ErrorCode::kBadField);
}

// Given a payload of each type that is empty (too short) or a valid one with a byte appended
// (trailing), when read, then the reason names the message type and the failing step, e.g.
// "FRAME: payload too short" (the parser passes it on as ParseEvent::detail).
TEST(ProtocolValidate, UndecodablePayload_ReasonNamesTheTypeAndTheStep) {
  std::set<ep::MessageType> seen;
  for (const auto& [stem, e] : ep::testing::golden_messages()) {
    const auto type = ep::type_of(e.message);
    seen.insert(type);
    const std::string name(ep::to_string(type));
    ep::Message out;
    const auto short_check = ep::read_payload(type, {}, out);  // every payload has >= 2 bytes
    EXPECT_EQ(short_check.code, ep::ErrorCode::kBadField) << stem;
    EXPECT_EQ(short_check.detail, name + ": payload too short");
    std::vector<std::uint8_t> payload;
    ep::write_payload(e.message, payload);
    payload.push_back(0);
    const auto trailing = ep::read_payload(type, payload, out);
    EXPECT_EQ(trailing.code, ep::ErrorCode::kBadField) << stem;
    const bool sized = type == ep::MessageType::kFrame || type == ep::MessageType::kGrasps;
    EXPECT_EQ(trailing.detail, name + (sized ? ": reserved or size" : ": trailing bytes"));
  }
  EXPECT_EQ(seen.size(), 8u);  // every v1 message type
}

TEST(ProtocolErrorCode, NamesAreStableAndDistinct) {
  std::set<std::string_view> names;
  for (std::uint16_t c = 0; c <= 16; ++c) {
    ASSERT_TRUE(ep::is_known(c));
    names.insert(ep::to_string(static_cast<ep::ErrorCode>(c)));
  }
  EXPECT_EQ(names.size(), 17u);
  EXPECT_FALSE(ep::is_known(17));
  EXPECT_EQ(ep::to_string(ep::ErrorCode::kBadPayloadCrc), "bad_payload_crc");
}
