#pragma once
// What every session of one server shares (private to server/net).
#include <cstdint>
#include <functional>
#include <string>

#include "edgegrasp/server/metrics/server_metrics.hpp"
#include "edgegrasp/server/net/frame_processor.hpp"
#include "edgegrasp/server/net/server.hpp"
#include "edgegrasp/server/support/log_throttle.hpp"

namespace edgegrasp::server::net {

// The server's answer to an accepted HELLO (SessionLimits, SPEC.md §8).
enum class Admission : std::uint8_t { kAdmitted, kServerFull, kDeviceFull };

struct SessionContext {
  ServerConfig config;
  bool tls = false;
  FrameProcessor* processor = nullptr;
  metrics::ServerMetrics* metrics = nullptr;
  // Admission, implemented by the server; each may be called from any session's strand.
  std::function<void(std::uint64_t)> on_tls_done;  // handshake finished, HELLO still to come
  std::function<Admission(std::uint64_t, const std::string& device)> establish;
  std::function<void(std::uint64_t)> on_closed;  // called from the session's destructor
  // Lines about peers that never authenticated: a flood of them logs one line a second.
  support::LogThrottle unauthenticated_log{std::chrono::milliseconds(1000)};
};

// Lets the server act on sessions without knowing their stream type. Thread-safe: each posts
// onto the session's strand.
class SessionHandle {
 public:
  virtual ~SessionHandle() = default;
  virtual void drain() = 0;
  // Makes room: a pending session closes at once; an established one gets ERROR overloaded
  // with `reason`, then closes.
  virtual void displace(std::string reason) = 0;
};

}  // namespace edgegrasp::server::net
