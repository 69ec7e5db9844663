#include "edgegrasp/protocol/message_view.hpp"

#include <string>
#include <vector>

namespace edgegrasp::protocol {
namespace {

HelloView view_of(const Hello& m) {
  return {m.version_min, m.version_max,     m.device_id, m.model_id,
          m.schemes,     m.latent_channels, m.downsample};
}
HelloAckView view_of(const HelloAck& m) {
  return {m.status, m.version, m.max_payload, m.idle_timeout_ms, m.reason};
}
FrameView view_of(const Frame& m) {
  return {m.capture_us,   m.scheme,      m.channels, m.height,     m.width,
          m.image_height, m.image_width, m.scale,    m.zero_point, m.data};
}
GraspsView view_of(const Grasps& m) {
  return {m.frame_seq, m.queue_us, m.decode_us, m.detect_us, m.grasps};
}
ErrorView view_of(const Error& m) {
  return {m.code, m.text};
}
Ping view_of(const Ping& m) {
  return m;
}
Pong view_of(const Pong& m) {
  return m;
}
Bye view_of(const Bye& m) {
  return m;
}

Ping owned(const Ping& m) {
  return m;
}
Pong owned(const Pong& m) {
  return m;
}
Bye owned(const Bye& m) {
  return m;
}
template <typename View>
auto owned(const View& m) -> decltype(to_owned(m)) {
  return to_owned(m);
}

}  // namespace

MessageType type_of(const MessageView& m) {
  return static_cast<MessageType>(
      static_cast<std::uint8_t>(m.index() + 1));  // variant order == type numbering
}

MessageView view(const Message& m) {
  return std::visit([](const auto& v) -> MessageView { return view_of(v); }, m);
}

EnvelopeView view(const Envelope& e) {
  return {e.seq, view(e.message)};
}

Hello to_owned(const HelloView& m) {
  return {m.version_min,     m.version_max, std::string(m.device_id), m.model_id, m.schemes,
          m.latent_channels, m.downsample};
}

HelloAck to_owned(const HelloAckView& m) {
  return {m.status, m.version, m.max_payload, m.idle_timeout_ms, std::string(m.reason)};
}

Grasps to_owned(const GraspsView& m) {
  return {m.frame_seq, m.queue_us, m.decode_us, m.detect_us,
          std::vector<Grasp>(m.grasps.begin(), m.grasps.end())};
}

Error to_owned(const ErrorView& m) {
  return {m.code, std::string(m.text)};
}

Frame to_owned(const FrameView& m) {
  Frame f;
  f.capture_us = m.capture_us;
  f.scheme = m.scheme;
  f.channels = m.channels;
  f.height = m.height;
  f.width = m.width;
  f.image_height = m.image_height;
  f.image_width = m.image_width;
  f.scale = m.scale;
  f.zero_point = m.zero_point;
  f.data.assign(m.data.begin(), m.data.end());
  return f;
}

Message to_owned(const MessageView& m) {
  return std::visit([](const auto& v) -> Message { return owned(v); }, m);
}

Envelope to_owned(const EnvelopeView& e) {
  return {e.seq, to_owned(e.message)};
}

}  // namespace edgegrasp::protocol
