#pragma once
// Per-server limits every session enforces, and the admission rules (SPEC.md §8).
//
// A connection is *pending* from accept until its HELLO is accepted (TLS handshake + HELLO) and
// *established* after. The two have separate budgets, so peers that never authenticate cannot
// take an established robot's place, nor the place of a robot that is about to authenticate for
// long: a full pending budget closes the oldest pending connection (first the oldest that has not
// finished TLS) to admit the new one, and each source address may hold only so many pending
// connections (its own oldest is closed first). Descriptors are bounded by
// max_connections + max_pending (+ the listeners): nothing refused keeps one.
#include <chrono>
#include <cstddef>
#include <cstdint>

namespace edgegrasp::server::net {

// What a HELLO does when its device already holds max_sessions_per_device sessions.
enum class DevicePolicy : std::uint8_t {
  kReplaceOldest,  // the device's oldest session gets ERROR overloaded and closes (a robot that
                   // reconnects after a silent network loss replaces its own zombie session)
  kRefuseNew,      // the new HELLO is refused with HELLO_ACK overloaded
};

struct SessionLimits {
  // Established sessions. A HELLO beyond it is refused with HELLO_ACK overloaded.
  std::size_t max_connections = 256;
  // Connections not yet established (TLS handshake or HELLO still to come), in all and per
  // source address.
  std::size_t max_pending = 64;
  std::size_t max_pending_per_source = 16;
  // TCP accept → HELLO accepted: covers the TLS handshake and the HELLO; a slow-loris client
  // holds a pending slot for at most this long.
  std::chrono::milliseconds handshake_timeout{2000};
  std::size_t max_sessions_per_device = 2;
  DevicePolicy device_policy = DevicePolicy::kReplaceOldest;
  // Nothing read, nothing written and no frame in flight after HELLO_ACK for this long: the
  // server closes (announced in HELLO_ACK; robots PING).
  std::chrono::milliseconds idle_timeout{30000};
  std::uint32_t max_payload = 4u * 1024u * 1024u;  // SPEC §4 default
  // Outgoing frames waiting to be written. Answers are one per FRAME and latest-wins keeps at
  // most two FRAMEs of a session alive, so 8 only fills when the robot stops reading; then the
  // session stops reading too until the queue drains below 8.
  std::size_t max_outgoing = 8;
  // Drain: how long a session may take to finish its in-flight frames after BYE or SIGTERM.
  std::chrono::milliseconds drain_timeout{10000};
};

// The descriptors a server with these limits may hold for connections (both budgets).
[[nodiscard]] constexpr std::size_t connection_descriptors(const SessionLimits& l) {
  return l.max_connections + l.max_pending;
}

// The limits shrunk to fit `available` descriptors for connections (the process limit less a
// reserve for listeners, model files and libraries), so the budgets, not EMFILE, are what
// refuses: the pending budget shrinks first (to 1 at least), then the established one (to 1).
// Returns `l` unchanged when it fits.
[[nodiscard]] constexpr SessionLimits fit_to_descriptors(SessionLimits l, std::size_t available) {
  if (connection_descriptors(l) <= available) return l;
  const std::size_t room = available < 2 ? 2 : available;
  l.max_connections = l.max_connections < room - 1 ? l.max_connections : room - 1;
  l.max_pending =
      room - l.max_connections < l.max_pending ? room - l.max_connections : l.max_pending;
  if (l.max_pending_per_source > l.max_pending) l.max_pending_per_source = l.max_pending;
  return l;
}

}  // namespace edgegrasp::server::net
