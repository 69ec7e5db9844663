#pragma once
// The robots' port: accepts connections (TLS 1.3 mutual auth, or plaintext with --insecure),
// runs one session per connection under the admission rules of SessionLimits (SPEC.md §8), and
// drains on request. The listener survives running out of descriptors.
#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/ssl/context.hpp>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>

#include "edgegrasp/server/metrics/server_metrics.hpp"
#include "edgegrasp/server/net/allowlist.hpp"
#include "edgegrasp/server/net/frame_processor.hpp"
#include "edgegrasp/server/net/model_catalog.hpp"
#include "edgegrasp/server/net/session_limits.hpp"

namespace edgegrasp::server::net {

struct ServerConfig {
  SessionLimits limits;
  // Schemes this server can process (bit 1 << Scheme); LATENT also needs a model in the catalog.
  std::uint32_t schemes = 0;
  // nullopt: every device whose certificate chains to the CA may connect.
  std::optional<Allowlist> allowlist;
  ModelCatalog models;
};

class Server {
 public:
  // `tls` == nullptr means plaintext (the app only allows that with --insecure). `processor`
  // and `metrics` must outlive the server and every session.
  Server(boost::asio::io_context& io, ServerConfig config, boost::asio::ssl::context* tls,
         FrameProcessor& processor, metrics::ServerMetrics& metrics);
  ~Server();
  Server(const Server&) = delete;
  Server& operator=(const Server&) = delete;

  void listen(const boost::asio::ip::tcp::endpoint& endpoint);  // throws system_error
  [[nodiscard]] unsigned short port() const;
  void start();

  // Stops accepting; each session finishes its in-flight frames, sends BYE(shutting_down) and
  // closes. `on_drained` runs on an I/O thread once the last session is gone.
  void drain(std::function<void()> on_drained);
  [[nodiscard]] std::size_t open_sessions() const;         // every live connection
  [[nodiscard]] std::size_t pending_sessions() const;      // not yet past HELLO, not displaced
  [[nodiscard]] std::size_t established_sessions() const;  // past HELLO, not displaced

  struct State;

 private:
  std::shared_ptr<State> state_;
};

}  // namespace edgegrasp::server::net
