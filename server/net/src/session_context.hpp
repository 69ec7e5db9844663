#pragma once
// What every session of one server shares (private to server/net).
#include <atomic>
#include <cstdint>
#include <functional>

#include "edgegrasp/server/metrics/server_metrics.hpp"
#include "edgegrasp/server/net/frame_processor.hpp"
#include "edgegrasp/server/net/server.hpp"

namespace edgegrasp::server::net {

struct SessionContext {
  ServerConfig config;
  bool tls = false;
  FrameProcessor* processor = nullptr;
  metrics::ServerMetrics* metrics = nullptr;
  std::function<void(std::uint64_t)> on_closed;  // called from the session's destructor
};

// Lets the server drain sessions without knowing their stream type.
class SessionHandle {
 public:
  virtual ~SessionHandle() = default;
  virtual void drain() = 0;  // thread-safe: posts onto the session's strand
};

}  // namespace edgegrasp::server::net
