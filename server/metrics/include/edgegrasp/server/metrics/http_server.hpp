#pragma once
// The operations endpoint (Boost.Beast, plain HTTP/1.1 on its own port):
//   GET /metrics  Prometheus text      GET /healthz  200 while the process runs
//   GET /readyz   200 once `ready()` is true (models loaded, accepting), else 503
// Meant for a scrape network, not the robots' port: it carries no secrets and no TLS, but its
// labels name the devices, so it binds to loopback unless told otherwise. A probe-only instance
// (no `metrics_text`: /metrics is 404) serves /healthz and /readyz to a kubelet or a balancer.
// The listener survives running out of descriptors (support::ResilientAcceptor).
#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <functional>
#include <memory>
#include <string>

namespace edgegrasp::server::metrics {

class HttpServer {
 public:
  struct Handlers {
    std::function<std::string()> metrics_text;  // empty: probe-only, /metrics is 404
    std::function<bool()> ready;
  };
  // Binds at once (throws boost::system::system_error on failure); port 0 picks a free one.
  HttpServer(boost::asio::io_context& io, const boost::asio::ip::tcp::endpoint& endpoint,
             Handlers handlers);
  ~HttpServer();
  HttpServer(const HttpServer&) = delete;
  HttpServer& operator=(const HttpServer&) = delete;

  void start();
  void stop();  // closes the acceptor; open exchanges finish by themselves
  [[nodiscard]] unsigned short port() const;

 private:
  struct State;
  std::unique_ptr<State> state_;
};

}  // namespace edgegrasp::server::metrics
