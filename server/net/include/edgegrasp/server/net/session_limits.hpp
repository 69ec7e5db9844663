#pragma once
// Per-server limits every session enforces.
#include <chrono>
#include <cstddef>
#include <cstdint>

namespace edgegrasp::server::net {

struct SessionLimits {
  std::size_t max_connections = 256;
  // TCP accept → HELLO_ACK written: covers the TLS handshake and the HELLO; a slow-loris
  // client holds a slot for at most this long.
  std::chrono::milliseconds handshake_timeout{5000};
  // Silence after HELLO_ACK before the server closes (announced in HELLO_ACK; robots PING).
  std::chrono::milliseconds idle_timeout{30000};
  std::uint32_t max_payload = 4u * 1024u * 1024u;  // SPEC §4 default
  // Outgoing frames waiting to be written. Answers are one per FRAME and latest-wins keeps at
  // most two FRAMEs of a session alive, so 8 only fills when the robot stops reading; then the
  // session stops reading too until the queue drains below 8.
  std::size_t max_outgoing = 8;
  // Drain: how long a session may take to finish its in-flight frames after BYE or SIGTERM.
  std::chrono::milliseconds drain_timeout{10000};
};

}  // namespace edgegrasp::server::net
