#include "edgegrasp/server/net/server.hpp"

#include <spdlog/spdlog.h>
#include <boost/asio/post.hpp>
#include <boost/asio/strand.hpp>

#include <map>
#include <mutex>

#include "session.hpp"

namespace edgegrasp::server::net {

namespace asio = boost::asio;
using tcp = asio::ip::tcp;

struct Server::State : std::enable_shared_from_this<Server::State> {
  State(asio::io_context& io_, asio::ssl::context* tls_)
      : io(io_), tls(tls_), acceptor(asio::make_strand(io_)) {}

  asio::io_context& io;
  asio::ssl::context* tls;
  tcp::acceptor acceptor;
  std::shared_ptr<SessionContext> ctx;

  mutable std::mutex mutex;  // guards the three below; sessions close on any I/O thread
  std::map<std::uint64_t, std::weak_ptr<SessionHandle>> sessions;
  std::uint64_t next_id = 1;
  bool draining = false;
  std::function<void()> on_drained;

  void accept() {
    acceptor.async_accept(
        asio::make_strand(io),
        [self = shared_from_this()](const boost::system::error_code& ec, tcp::socket socket) {
          if (ec == asio::error::operation_aborted || !self->acceptor.is_open()) return;
          if (!ec) self->admit(std::move(socket));
          // EMFILE and friends are transient: keep accepting (the connection limit keeps this
          // rare).
          if (ec) spdlog::warn("accept: {}", ec.message());
          self->accept();
        });
  }

  void admit(tcp::socket socket) {
    boost::system::error_code ignored;
    socket.set_option(tcp::no_delay(true), ignored);
    std::shared_ptr<SessionHandle> session;
    std::uint64_t id = 0;
    bool overloaded = false;
    {
      const std::lock_guard lock(mutex);
      if (draining) return;  // socket closes as it goes out of scope
      id = next_id++;
      overloaded = sessions.size() >= ctx->config.limits.max_connections;
    }
    if (tls != nullptr) {
      auto s = std::make_shared<Session<TlsStream>>(TlsStream(std::move(socket), *tls), ctx, id,
                                                    overloaded);
      s->start();
      session = s;
    } else {
      auto s = std::make_shared<Session<PlainStream>>(std::move(socket), ctx, id, overloaded);
      s->start();
      session = s;
    }
    const std::lock_guard lock(mutex);
    // An overloaded session only says so and closes; it does not count against the limit.
    if (!overloaded) sessions.emplace(id, session);
  }

  void closed(std::uint64_t id) {
    std::function<void()> done;
    {
      const std::lock_guard lock(mutex);
      sessions.erase(id);
      if (draining && sessions.empty() && on_drained) done = std::exchange(on_drained, nullptr);
    }
    if (done) asio::post(io, std::move(done));
  }
};

Server::Server(asio::io_context& io, ServerConfig config, asio::ssl::context* tls,
               FrameProcessor& processor, metrics::ServerMetrics& metrics)
    : state_(std::make_shared<State>(io, tls)) {
  state_->ctx = std::make_shared<SessionContext>();
  state_->ctx->config = std::move(config);
  state_->ctx->tls = tls != nullptr;
  state_->ctx->processor = &processor;
  state_->ctx->metrics = &metrics;
  // A weak reference: sessions may outlive the Server object during shutdown.
  state_->ctx->on_closed = [weak = std::weak_ptr<State>(state_)](std::uint64_t id) {
    if (auto s = weak.lock()) s->closed(id);
  };
}

Server::~Server() {
  boost::system::error_code ignored;
  state_->acceptor.close(ignored);
}

void Server::listen(const tcp::endpoint& endpoint) {
  auto& a = state_->acceptor;
  a.open(endpoint.protocol());
  a.set_option(asio::socket_base::reuse_address(true));
  a.bind(endpoint);
  a.listen(asio::socket_base::max_listen_connections);
}

unsigned short Server::port() const {
  return state_->acceptor.local_endpoint().port();
}

void Server::start() {
  asio::post(state_->acceptor.get_executor(), [s = state_] { s->accept(); });
}

void Server::drain(std::function<void()> on_drained) {
  std::vector<std::shared_ptr<SessionHandle>> live;
  bool already_empty = false;
  {
    const std::lock_guard lock(state_->mutex);
    state_->draining = true;
    for (auto& [id, weak] : state_->sessions) {
      if (auto s = weak.lock()) live.push_back(std::move(s));
    }
    already_empty = state_->sessions.empty();
    if (!already_empty) state_->on_drained = std::move(on_drained);
  }
  asio::post(state_->acceptor.get_executor(), [s = state_] {
    boost::system::error_code ignored;
    s->acceptor.close(ignored);
  });
  for (auto& s : live) s->drain();
  if (already_empty && on_drained) asio::post(state_->io, std::move(on_drained));
}

std::size_t Server::open_sessions() const {
  const std::lock_guard lock(state_->mutex);
  return state_->sessions.size();
}

}  // namespace edgegrasp::server::net
