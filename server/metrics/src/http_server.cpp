#include "edgegrasp/server/metrics/http_server.hpp"

#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <chrono>

#include "edgegrasp/server/support/resilient_acceptor.hpp"

namespace edgegrasp::server::metrics {

namespace asio = boost::asio;
namespace beast = boost::beast;
namespace http = beast::http;
using tcp = asio::ip::tcp;

struct HttpServer::State {
  State(asio::io_context& io, const tcp::endpoint& ep, Handlers h)
      : acceptor(io, "metrics port"), handlers(std::make_shared<const Handlers>(std::move(h))) {
    acceptor.listen(ep);
  }
  support::ResilientAcceptor acceptor;
  std::shared_ptr<const Handlers> handlers;  // shared with exchanges that outlive a stop()
};

namespace {

// One request per connection, then close: scrapers reconnect each interval anyway, and a
// connection that sends nothing costs at most the 5 s read deadline.
class Exchange : public std::enable_shared_from_this<Exchange> {
 public:
  Exchange(tcp::socket socket, std::shared_ptr<const HttpServer::Handlers> handlers)
      : stream_(std::move(socket)), handlers_(std::move(handlers)) {}

  void run() {
    stream_.expires_after(std::chrono::seconds(5));
    http::async_read(stream_, buffer_, request_,
                     [self = shared_from_this()](beast::error_code ec, std::size_t) {
                       if (!ec) self->respond();
                     });
  }

 private:
  void respond() {
    response_.version(request_.version());
    response_.keep_alive(false);
    response_.set(http::field::server, "edgegrasp-server");
    const auto target = std::string(request_.target());
    if (request_.method() != http::verb::get && request_.method() != http::verb::head) {
      reply(http::status::method_not_allowed, "text/plain", "GET only\n");
    } else if (target == "/metrics" && handlers_->metrics_text) {
      reply(http::status::ok, "text/plain; version=0.0.4; charset=utf-8",
            handlers_->metrics_text());
    } else if (target == "/healthz") {
      reply(http::status::ok, "text/plain", "ok\n");
    } else if (target == "/readyz") {
      const bool ready = handlers_->ready && handlers_->ready();
      reply(ready ? http::status::ok : http::status::service_unavailable, "text/plain",
            ready ? "ready\n" : "not ready\n");
    } else {
      reply(http::status::not_found, "text/plain", "not found\n");
    }
  }

  void reply(http::status status, const char* type, std::string body) {
    response_.result(status);
    response_.set(http::field::content_type, type);
    response_.body() = std::move(body);
    response_.prepare_payload();
    http::async_write(stream_, response_,
                      [self = shared_from_this()](beast::error_code, std::size_t) {
                        beast::error_code ignored;
                        self->stream_.socket().shutdown(tcp::socket::shutdown_send, ignored);
                      });
  }

  beast::tcp_stream stream_;
  std::shared_ptr<const HttpServer::Handlers> handlers_;
  beast::flat_buffer buffer_;
  http::request<http::string_body> request_;
  http::response<http::string_body> response_;
};

}  // namespace

HttpServer::HttpServer(asio::io_context& io, const tcp::endpoint& endpoint, Handlers handlers)
    : state_(std::make_unique<State>(io, endpoint, std::move(handlers))) {}

HttpServer::~HttpServer() {
  stop();
}

void HttpServer::start() {
  state_->acceptor.start([handlers = state_->handlers](tcp::socket socket) {
    std::make_shared<Exchange>(std::move(socket), handlers)->run();
  });
}

void HttpServer::stop() {
  state_->acceptor.close();
}

unsigned short HttpServer::port() const {
  return state_->acceptor.port();
}

}  // namespace edgegrasp::server::metrics
