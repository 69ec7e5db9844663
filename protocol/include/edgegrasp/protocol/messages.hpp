// The messages of protocol v1 (SPEC.md §5) as plain values.
#pragma once

#include <cstdint>
#include <string>
#include <variant>
#include <vector>

#include "edgegrasp/protocol/error_code.hpp"
#include "edgegrasp/protocol/grasp.hpp"

namespace edgegrasp::protocol {

inline constexpr std::uint16_t kProtocolVersion = 1;  // the highest version this library speaks

enum class MessageType : std::uint8_t {
  kHello = 1,
  kHelloAck = 2,
  kFrame = 3,
  kGrasps = 4,
  kPing = 5,
  kPong = 6,
  kError = 7,
  kBye = 8,
};

// Offloading schemes: how a FRAME's payload carries the image.
enum class Scheme : std::uint8_t {
  kLatent = 1,  // int8 latent symbols, rANS-coded with the model's tables (models/FORMAT.md)
  kJpeg = 2,    // a baseline JPEG file
  kRaw = 3,     // uint8 RGB, interleaved, row-major
};

// Bit (1 << scheme) of HELLO.schemes.
constexpr std::uint32_t scheme_bit(Scheme s) {
  return 1u << static_cast<unsigned>(s);
}

struct Hello {
  std::uint16_t version_min = kProtocolVersion;
  std::uint16_t version_max = kProtocolVersion;
  std::string device_id;       // 1..64 chars of [A-Za-z0-9._-]; must match the client certificate
  std::uint64_t model_id = 0;  // the edge model file's id; 0 = no latent model
  std::uint32_t schemes = 0;   // OR of scheme_bit(); at least one
  std::uint16_t latent_channels = 0;  // codec shape; all 0 when schemes lacks LATENT
  std::uint16_t downsample = 0;
  friend bool operator==(const Hello&, const Hello&) = default;
};

struct HelloAck {
  ErrorCode status = ErrorCode::kOk;         // kOk = accepted; else the refusal's reason
  std::uint16_t version = kProtocolVersion;  // the negotiated version (0 when refused)
  std::uint32_t max_payload = 0;             // the server's payload limit in bytes
  std::uint32_t idle_timeout_ms = 0;         // the server closes a session silent for this long
  std::string reason;                        // human-readable, at most 256 bytes
  friend bool operator==(const HelloAck&, const HelloAck&) = default;
};

struct Frame {
  std::uint64_t capture_us = 0;  // capture time, edge clock, microseconds
  Scheme scheme = Scheme::kLatent;
  // LATENT: latent channels, rows, columns. RAW: 3, image_h, image_w. JPEG: 3, image_h, image_w.
  std::uint16_t channels = 0, height = 0, width = 0;
  std::uint16_t image_height = 0, image_width = 0;  // the captured image (the crop after decoding)
  float scale = 0.0f;           // LATENT: the quantization step Delta; else 1/255
  std::int32_t zero_point = 0;  // LATENT: 0; RAW: 0; JPEG: 0
  std::vector<std::uint8_t> data;
  friend bool operator==(const Frame&, const Frame&) = default;
};

struct Grasps {
  std::uint32_t frame_seq = 0;  // the seq of the FRAME these grasps answer
  std::uint32_t queue_us = 0, decode_us = 0, detect_us = 0;  // server-side times
  std::vector<Grasp> grasps;                                 // best first
  friend bool operator==(const Grasps&, const Grasps&) = default;
};

struct Ping {
  std::uint64_t sent_us = 0;  // sender's clock
  friend bool operator==(const Ping&, const Ping&) = default;
};

struct Pong {
  std::uint64_t echo_us = 0;    // Ping.sent_us, echoed: RTT = now - echo_us on the pinger's clock
  std::uint64_t server_us = 0;  // responder's clock at reply time
  friend bool operator==(const Pong&, const Pong&) = default;
};

struct Error {
  ErrorCode code = ErrorCode::kInternal;
  std::string text;  // at most 1024 bytes
  friend bool operator==(const Error&, const Error&) = default;
};

struct Bye {
  ErrorCode reason = ErrorCode::kOk;
  friend bool operator==(const Bye&, const Bye&) = default;
};

using Message = std::variant<Hello, HelloAck, Frame, Grasps, Ping, Pong, Error, Bye>;

MessageType type_of(const Message& m);
std::string_view to_string(MessageType t);

// A message with its framing: the sequence number (per direction, strictly increasing).
struct Envelope {
  std::uint32_t seq = 0;
  Message message;
  friend bool operator==(const Envelope&, const Envelope&) = default;
};

}  // namespace edgegrasp::protocol
