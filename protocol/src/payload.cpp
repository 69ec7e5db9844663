#include "edgegrasp/protocol/payload.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <numbers>
#include <stdexcept>
#include <string_view>
#include <type_traits>

#include "byte_io.hpp"
#include "edgegrasp/protocol/limits.hpp"
#include "payload_read.hpp"

namespace edgegrasp::protocol {
namespace {

using detail::Check;
using detail::Reader;
using detail::Writer;

constexpr std::size_t kGraspBytes = 44;       // SPEC.md §5.4
constexpr std::size_t kFrameFieldBytes = 32;  // SPEC.md §5.3, up to data_length included

// The checks' reasons are string literals: nothing is built or allocated unless one fails, and
// then only once, at the public boundary (FieldCheck's string).
Check bad(const char* reason) {
  return {ErrorCode::kBadField, reason};
}

FieldCheck to_field_check(Check c) {
  return {c.code, c.reason != nullptr ? std::string(c.reason) : std::string()};
}

bool valid_device_id(std::string_view id) {
  if (id.empty() || id.size() > kMaxDeviceIdLength) return false;
  return std::all_of(id.begin(), id.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '.' ||
           c == '_' || c == '-';
  });
}

bool finite(float v) {
  return std::isfinite(v);
}

constexpr std::uint32_t kKnownSchemes =
    scheme_bit(Scheme::kLatent) | scheme_bit(Scheme::kJpeg) | scheme_bit(Scheme::kRaw);

Check check(const HelloView& m) {
  if (m.version_min == 0 || m.version_min > m.version_max) return bad("hello.version range");
  if (!valid_device_id(m.device_id)) return bad("hello.device_id: 1..64 of [A-Za-z0-9._-]");
  if (m.schemes == 0 || (m.schemes & ~kKnownSchemes) != 0) return bad("hello.schemes");
  const bool latent = (m.schemes & scheme_bit(Scheme::kLatent)) != 0;
  if (latent && (m.model_id == 0 || m.latent_channels == 0 || m.downsample == 0)) {
    return bad("hello: LATENT needs model_id, latent_channels and downsample");
  }
  if (!latent && (m.latent_channels != 0 || m.downsample != 0)) {
    return bad("hello: codec shape without LATENT");
  }
  if (m.latent_channels > 1024 || m.downsample > 64) return bad("hello: codec shape too large");
  return {};
}

Check check(const HelloAckView& m) {
  if (!is_known(static_cast<std::uint16_t>(m.status))) return bad("hello_ack.status");
  const bool accepted = m.status == ErrorCode::kOk;
  if (accepted && m.version == 0) return bad("hello_ack.version");
  if (accepted && m.max_payload == 0) return bad("hello_ack.max_payload");
  if (m.max_payload > kMaxPayloadCeiling) return bad("hello_ack.max_payload above 16 MiB");
  if (m.reason.size() > kMaxReasonLength) return bad("hello_ack.reason longer than 256");
  return {};
}

inline Check check(const FrameView& m) {
  const auto dims_ok = [](std::uint16_t v) { return v >= 1 && v <= kMaxTensorDim; };
  if (!dims_ok(m.channels) || !dims_ok(m.height) || !dims_ok(m.width)) return bad("frame.shape");
  if (!dims_ok(m.image_height) || !dims_ok(m.image_width)) return bad("frame.image size");
  if (!finite(m.scale) || !(m.scale > 0.0f)) return bad("frame.scale must be finite and > 0");
  if (m.zero_point != 0) return bad("frame.zero_point must be 0 (every v1 scheme)");
  switch (m.scheme) {
    case Scheme::kLatent:
      if (m.data.size() % 2 != 0 || m.data.size() < 4) return bad("frame: rANS stream length");
      return {};
    case Scheme::kRaw: {
      if (m.channels != 3 || m.height != m.image_height || m.width != m.image_width) {
        return bad("frame: RAW shape must be 3 x image_height x image_width");
      }
      const std::size_t want = std::size_t{3} * m.height * m.width;
      if (m.data.size() != want) return bad("frame: RAW data size != 3*h*w");
      return {};
    }
    case Scheme::kJpeg:
      if (m.channels != 3) return bad("frame: JPEG channels must be 3");
      if (m.data.size() < 4 || m.data[0] != 0xFF || m.data[1] != 0xD8) {
        return bad("frame: JPEG data lacks the SOI marker");
      }
      return {};
  }
  return bad("frame.scheme");
}

Check check(const Grasp& g) {
  constexpr float kHalfPi = std::numbers::pi_v<float> / 2.0f;
  for (float v : {g.cx, g.cy, g.width, g.height, g.angle, g.score, g.object.x0, g.object.y0,
                  g.object.x1, g.object.y1}) {
    if (!finite(v)) return bad("grasp: non-finite value");
  }
  if (g.width < 0.0f || g.height < 0.0f) return bad("grasp: negative size");
  if (g.angle < -kHalfPi || g.angle >= kHalfPi) return bad("grasp.angle outside [-pi/2, pi/2)");
  if (g.score < 0.0f || g.score > 1.0f) return bad("grasp.score outside [0, 1]");
  if (g.object.x1 < g.object.x0 || g.object.y1 < g.object.y0) return bad("grasp.object box");
  return {};
}

Check check(const GraspsView& m) {
  if (m.grasps.size() > kMaxGrasps) return bad("grasps.count above 1024");
  for (const auto& g : m.grasps) {
    if (auto c = check(g); !c) return c;
  }
  return {};
}

Check check(const Ping&) {
  return {};
}
Check check(const Pong&) {
  return {};
}

Check check(const ErrorView& m) {
  if (!is_known(static_cast<std::uint16_t>(m.code)) || m.code == ErrorCode::kOk) {
    return bad("error.code");
  }
  if (m.text.size() > kMaxErrorTextLength) return bad("error.text longer than 1024");
  return {};
}

Check check(const Bye& m) {
  if (!is_known(static_cast<std::uint16_t>(m.reason))) return bad("bye.reason");
  return {};
}

// ---- writing ----
void put(Writer& w, const HelloView& m) {
  w.put(m.version_min);
  w.put(m.version_max);
  w.str8(m.device_id);
  w.put(m.model_id);
  w.put(m.schemes);
  w.put(m.latent_channels);
  w.put(m.downsample);
}
void put(Writer& w, const HelloAckView& m) {
  w.put(static_cast<std::uint16_t>(m.status));
  w.put(m.version);
  w.put(m.max_payload);
  w.put(m.idle_timeout_ms);
  w.str16(m.reason);
}
void put(Writer& w, const FrameView& m) {
  w.put(m.capture_us);
  w.put(static_cast<std::uint8_t>(m.scheme));
  w.put(std::uint8_t{0});
  w.put(m.channels);
  w.put(m.height);
  w.put(m.width);
  w.put(m.image_height);
  w.put(m.image_width);
  w.put(m.scale);
  w.put(m.zero_point);
  w.put(static_cast<std::uint32_t>(m.data.size()));
  w.bytes(m.data);
}
void put(Writer& w, const GraspsView& m) {
  w.put(m.frame_seq);
  w.put(m.queue_us);
  w.put(m.decode_us);
  w.put(m.detect_us);
  w.put(static_cast<std::uint16_t>(m.grasps.size()));
  w.put(std::uint16_t{0});
  for (const auto& g : m.grasps) {
    for (float v : {g.cx, g.cy, g.width, g.height, g.angle, g.score, g.object.x0, g.object.y0,
                    g.object.x1, g.object.y1}) {
      w.put(v);
    }
    w.put(g.object_id);
    w.put(std::uint16_t{0});
  }
}
void put(Writer& w, const Ping& m) {
  w.put(m.sent_us);
}
void put(Writer& w, const Pong& m) {
  w.put(m.echo_us);
  w.put(m.server_us);
}
void put(Writer& w, const ErrorView& m) {
  w.put(static_cast<std::uint16_t>(m.code));
  w.str16(m.text);
}
void put(Writer& w, const Bye& m) {
  w.put(static_cast<std::uint16_t>(m.reason));
}

// ---- reading ----
// Each returns false when a reserved field is non-zero or the payload is short; the caller turns
// that into a bad-field result.
bool get(Reader& r, HelloView& m) {
  m.version_min = r.get<std::uint16_t>();
  m.version_max = r.get<std::uint16_t>();
  m.device_id = r.str(r.get<std::uint8_t>());
  m.model_id = r.get<std::uint64_t>();
  m.schemes = r.get<std::uint32_t>();
  m.latent_channels = r.get<std::uint16_t>();
  m.downsample = r.get<std::uint16_t>();
  return true;
}
bool get(Reader& r, HelloAckView& m) {
  m.status = static_cast<ErrorCode>(r.get<std::uint16_t>());
  m.version = r.get<std::uint16_t>();
  m.max_payload = r.get<std::uint32_t>();
  m.idle_timeout_ms = r.get<std::uint32_t>();
  m.reason = r.str(r.get<std::uint16_t>());
  return true;
}
bool get(Reader& r, FrameView& m) {
  m.capture_us = r.get<std::uint64_t>();
  m.scheme = static_cast<Scheme>(r.get<std::uint8_t>());
  const bool reserved_ok = r.get<std::uint8_t>() == 0;
  m.channels = r.get<std::uint16_t>();
  m.height = r.get<std::uint16_t>();
  m.width = r.get<std::uint16_t>();
  m.image_height = r.get<std::uint16_t>();
  m.image_width = r.get<std::uint16_t>();
  m.scale = r.get<float>();
  m.zero_point = r.get<std::int32_t>();
  const auto n = r.get<std::uint32_t>();
  if (!r.ok() || n != r.remaining()) return false;
  m.data = r.rest();
  return reserved_ok;
}
bool get(Reader& r, GraspsView& m, std::vector<Grasp>& storage) {
  m.frame_seq = r.get<std::uint32_t>();
  m.queue_us = r.get<std::uint32_t>();
  m.decode_us = r.get<std::uint32_t>();
  m.detect_us = r.get<std::uint32_t>();
  const auto count = r.get<std::uint16_t>();
  bool reserved_ok = r.get<std::uint16_t>() == 0;
  // 44 bytes per grasp: checked before growing the storage, so a lying count cannot allocate.
  if (!r.ok() || count > kMaxGrasps || r.remaining() != std::size_t{count} * kGraspBytes) {
    return false;
  }
  storage.resize(count);
  for (auto& g : storage) {
    for (float* v : {&g.cx, &g.cy, &g.width, &g.height, &g.angle, &g.score, &g.object.x0,
                     &g.object.y0, &g.object.x1, &g.object.y1}) {
      *v = r.get<float>();
    }
    g.object_id = r.get<std::uint16_t>();
    reserved_ok = reserved_ok && r.get<std::uint16_t>() == 0;
  }
  m.grasps = storage;
  return reserved_ok;
}
bool get(Reader& r, Ping& m) {
  m.sent_us = r.get<std::uint64_t>();
  return true;
}
bool get(Reader& r, Pong& m) {
  m.echo_us = r.get<std::uint64_t>();
  m.server_us = r.get<std::uint64_t>();
  return true;
}
bool get(Reader& r, ErrorView& m) {
  m.code = static_cast<ErrorCode>(r.get<std::uint16_t>());
  m.text = r.str(r.get<std::uint16_t>());
  return true;
}
bool get(Reader& r, Bye& m) {
  m.reason = static_cast<ErrorCode>(r.get<std::uint16_t>());
  return true;
}

// Each message type's fields without the payload, plus its variable part.
std::size_t size_of(const HelloView& m) {
  return 2 + 2 + 1 + m.device_id.size() + 8 + 4 + 2 + 2;
}
std::size_t size_of(const HelloAckView& m) {
  return 2 + 2 + 4 + 4 + 2 + m.reason.size();
}
std::size_t size_of(const FrameView& m) {
  return kFrameFieldBytes + m.data.size();
}
std::size_t size_of(const GraspsView& m) {
  return 4 * 4 + 2 + 2 + kGraspBytes * m.grasps.size();
}
std::size_t size_of(const Ping&) {
  return 8;
}
std::size_t size_of(const Pong&) {
  return 16;
}
std::size_t size_of(const ErrorView& m) {
  return 2 + 2 + m.text.size();
}
std::size_t size_of(const Bye&) {
  return 2;
}

template <typename T>
bool get_fields(Reader& r, T& m, std::vector<Grasp>& grasps) {
  if constexpr (std::is_same_v<T, GraspsView>) {
    return get(r, m, grasps);
  } else {
    return get(r, m);
  }
}

// What a payload that does not decode is refused with, per message type (index = type - 1):
// to_string(type) followed by the failing step.
struct ReadReasons {
  const char* too_short;
  const char* reserved_or_size;
  const char* trailing;
};
#define EDGEGRASP_READ_REASONS(name) \
  { name ": payload too short", name ": reserved or size", name ": trailing bytes" }
constexpr ReadReasons kReadReasons[] = {
    EDGEGRASP_READ_REASONS("HELLO"), EDGEGRASP_READ_REASONS("HELLO_ACK"),
    EDGEGRASP_READ_REASONS("FRAME"), EDGEGRASP_READ_REASONS("GRASPS"),
    EDGEGRASP_READ_REASONS("PING"),  EDGEGRASP_READ_REASONS("PONG"),
    EDGEGRASP_READ_REASONS("ERROR"), EDGEGRASP_READ_REASONS("BYE"),
};
#undef EDGEGRASP_READ_REASONS

// `type` is T's message type (read_payload's switch pairs them); it names the message in errors.
template <typename T>
Check read_as(MessageType type, std::span<const std::uint8_t> payload, MessageView& out,
              std::vector<Grasp>& grasps) {
  Reader r(payload);
  T& m = out.emplace<T>();  // read straight into the result (on failure the parser clears it)
  const bool fields_ok = get_fields(r, m, grasps);
  const ReadReasons& why = kReadReasons[static_cast<std::size_t>(type) - 1];
  if (!r.ok()) return bad(why.too_short);
  if (!fields_ok) return bad(why.reserved_or_size);
  if (!r.done()) return bad(why.trailing);
  return check(m);
}

// FRAME, the one message per camera frame, read without the Reader's per-field bounds checks
// once its 32 fixed bytes are known to be there: the same fields, results and reasons as
// read_as<FrameView> (which takes a payload shorter than that).
template <typename T>
T load(const std::uint8_t* p) {
  T v{};
  std::memcpy(&v, p, sizeof(T));
  return v;
}

Check read_frame(std::span<const std::uint8_t> payload, MessageView& out,
                 std::vector<Grasp>& grasps) {
  if (payload.size() < kFrameFieldBytes) {
    return read_as<FrameView>(MessageType::kFrame, payload, out, grasps);
  }
  FrameView& m = out.emplace<FrameView>();
  const std::uint8_t* p = payload.data();
  m.capture_us = load<std::uint64_t>(p);
  m.scheme = static_cast<Scheme>(p[8]);
  const bool reserved_ok = p[9] == 0;
  m.channels = load<std::uint16_t>(p + 10);
  m.height = load<std::uint16_t>(p + 12);
  m.width = load<std::uint16_t>(p + 14);
  m.image_height = load<std::uint16_t>(p + 16);
  m.image_width = load<std::uint16_t>(p + 18);
  m.scale = load<float>(p + 20);
  m.zero_point = load<std::int32_t>(p + 24);
  const auto n = load<std::uint32_t>(p + 28);
  const auto& why = kReadReasons[static_cast<std::size_t>(MessageType::kFrame) - 1];
  if (n != payload.size() - kFrameFieldBytes) return bad(why.reserved_or_size);
  m.data = payload.subspan(kFrameFieldBytes);
  if (!reserved_ok) return bad(why.reserved_or_size);
  return check(m);
}

}  // namespace

FieldCheck validate(const MessageView& m) {
  return to_field_check(std::visit([](const auto& v) { return check(v); }, m));
}

FieldCheck validate(const Message& m) {
  return validate(view(m));
}

std::size_t payload_size(const MessageView& m) {
  return std::visit([](const auto& v) { return size_of(v); }, m);
}

void write_payload(const MessageView& m, std::span<std::uint8_t> out) {
  if (out.size() != payload_size(m)) throw std::invalid_argument("write_payload: buffer size");
  Writer w(out);
  std::visit([&w](const auto& v) { put(w, v); }, m);
}

void write_payload(const Message& m, std::vector<std::uint8_t>& out) {
  const auto v = view(m);
  const std::size_t start = out.size();
  out.resize(start + payload_size(v));
  write_payload(v, std::span<std::uint8_t>(out).subspan(start));
}

namespace detail {

Check read_payload_in_place(MessageType type, std::span<const std::uint8_t> payload,
                            MessageView& out, std::vector<Grasp>& grasps) {
  switch (type) {
    case MessageType::kHello:
      return read_as<HelloView>(type, payload, out, grasps);
    case MessageType::kHelloAck:
      return read_as<HelloAckView>(type, payload, out, grasps);
    case MessageType::kFrame:
      return read_frame(payload, out, grasps);
    case MessageType::kGrasps:
      return read_as<GraspsView>(type, payload, out, grasps);
    case MessageType::kPing:
      return read_as<Ping>(type, payload, out, grasps);
    case MessageType::kPong:
      return read_as<Pong>(type, payload, out, grasps);
    case MessageType::kError:
      return read_as<ErrorView>(type, payload, out, grasps);
    case MessageType::kBye:
      return read_as<Bye>(type, payload, out, grasps);
  }
  return {ErrorCode::kBadType, "unknown message type"};
}

}  // namespace detail

FieldCheck read_payload(MessageType type, std::span<const std::uint8_t> payload, MessageView& out,
                        std::vector<Grasp>& grasps) {
  return to_field_check(detail::read_payload_in_place(type, payload, out, grasps));
}

FieldCheck read_payload(MessageType type, std::span<const std::uint8_t> payload, Message& out) {
  MessageView v;
  std::vector<Grasp> grasps;
  auto check = read_payload(type, payload, v, grasps);
  if (check) out = to_owned(v);
  return check;
}

}  // namespace edgegrasp::protocol
