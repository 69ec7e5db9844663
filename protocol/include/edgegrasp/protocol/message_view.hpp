// The messages of protocol v1 as views: the same fields as messages.hpp, with the variable-length
// parts (strings, FRAME data, grasps) borrowed instead of owned. The parser hands these out
// (spans into the bytes it was fed or its own buffer); the encoder takes them, so a sender can
// put a FRAME on the wire straight from the buffer its bitstream is in.
#pragma once

#include <cstdint>
#include <span>
#include <string_view>
#include <variant>

#include "edgegrasp/protocol/error_code.hpp"
#include "edgegrasp/protocol/grasp.hpp"
#include "edgegrasp/protocol/messages.hpp"

namespace edgegrasp::protocol {

struct HelloView {
  std::uint16_t version_min = kProtocolVersion;
  std::uint16_t version_max = kProtocolVersion;
  std::string_view device_id;
  std::uint64_t model_id = 0;
  std::uint32_t schemes = 0;
  std::uint16_t latent_channels = 0;
  std::uint16_t downsample = 0;
};

struct HelloAckView {
  ErrorCode status = ErrorCode::kOk;
  std::uint16_t version = kProtocolVersion;
  std::uint32_t max_payload = 0;
  std::uint32_t idle_timeout_ms = 0;
  std::string_view reason;
};

struct FrameView {
  std::uint64_t capture_us = 0;
  Scheme scheme = Scheme::kLatent;
  std::uint16_t channels = 0, height = 0, width = 0;
  std::uint16_t image_height = 0, image_width = 0;
  float scale = 0.0f;
  std::int32_t zero_point = 0;
  std::span<const std::uint8_t> data;
};

struct GraspsView {
  std::uint32_t frame_seq = 0;
  std::uint32_t queue_us = 0, decode_us = 0, detect_us = 0;
  std::span<const Grasp> grasps;
};

struct ErrorView {
  ErrorCode code = ErrorCode::kInternal;
  std::string_view text;
};

// Same order as Message: index + 1 is the message type.
using MessageView =
    std::variant<HelloView, HelloAckView, FrameView, GraspsView, Ping, Pong, ErrorView, Bye>;

struct EnvelopeView {
  std::uint32_t seq = 0;
  MessageView message;
};

MessageType type_of(const MessageView& m);

// Borrows `m`'s parts: valid while `m` lives unchanged.
MessageView view(const Message& m);
EnvelopeView view(const Envelope& e);

// Copies the borrowed parts into an owning message.
Hello to_owned(const HelloView& m);
HelloAck to_owned(const HelloAckView& m);
Frame to_owned(const FrameView& m);
Grasps to_owned(const GraspsView& m);
Error to_owned(const ErrorView& m);
Message to_owned(const MessageView& m);
Envelope to_owned(const EnvelopeView& e);

}  // namespace edgegrasp::protocol
