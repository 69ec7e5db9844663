#include "edgegrasp/server/net/server.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>
#include <boost/asio/post.hpp>

#include <map>
#include <mutex>

#include "edgegrasp/server/support/resilient_acceptor.hpp"
#include "session.hpp"

namespace edgegrasp::server::net {

namespace asio = boost::asio;
using tcp = asio::ip::tcp;

namespace {

enum class Stage : std::uint8_t { kHandshake, kAwaitHello, kEstablished };

// One live connection as the admission rules see it.
struct Entry {
  std::weak_ptr<SessionHandle> handle;
  asio::ip::address source;
  Stage stage = Stage::kHandshake;
  std::string device;      // once established
  bool displaced = false;  // told to make room; no longer counted, gone once it has closed
};

}  // namespace

struct Server::State : std::enable_shared_from_this<Server::State> {
  State(asio::io_context& io_, asio::ssl::context* tls_)
      : io(io_), tls(tls_), acceptor(io_, "robots' port") {}

  asio::io_context& io;
  asio::ssl::context* tls;
  support::ResilientAcceptor acceptor;
  std::shared_ptr<SessionContext> ctx;

  mutable std::mutex mutex;  // guards the members below; sessions call in from any I/O thread
  std::map<std::uint64_t, Entry> sessions;  // by id, which is arrival order: oldest first
  std::uint64_t next_id = 1;
  bool draining = false;
  std::function<void()> on_drained;

  const SessionLimits& limits() const { return ctx->config.limits; }

  static bool pending(const Entry& e) { return !e.displaced && e.stage != Stage::kEstablished; }

  // The pending connection to close so that one more from `source` fits, or 0. Lock held.
  std::uint64_t pick_pending_victim(const asio::ip::address& source) const {
    std::size_t from_source = 0;
    std::size_t all = 0;
    for (const auto& [id, e] : sessions) {
      if (!pending(e)) continue;
      ++all;
      if (e.source == source) ++from_source;
    }
    // Prefer a connection that has not even finished TLS: it has shown nothing.
    const auto oldest = [this](auto&& match) -> std::uint64_t {
      for (const auto stage : {Stage::kHandshake, Stage::kAwaitHello}) {
        for (const auto& [id, e] : sessions) {
          if (pending(e) && e.stage == stage && match(e)) return id;
        }
      }
      return 0;
    };
    if (from_source >= std::max<std::size_t>(1, limits().max_pending_per_source)) {
      return oldest([&source](const Entry& e) { return e.source == source; });
    }
    if (all >= std::max<std::size_t>(1, limits().max_pending)) {
      return oldest([](const Entry&) { return true; });
    }
    return 0;
  }

  void admit(tcp::socket socket) {
    boost::system::error_code ec;
    socket.set_option(tcp::no_delay(true), ec);
    const auto remote = socket.remote_endpoint(ec);
    if (ec) return;  // already gone (reset in the backlog); the socket closes here
    std::shared_ptr<SessionHandle> victim;
    std::uint64_t id = 0;
    {
      const std::lock_guard lock(mutex);
      if (draining) return;  // socket closes as it goes out of scope
      if (const auto v = pick_pending_victim(remote.address()); v != 0) {
        auto& e = sessions.at(v);
        e.displaced = true;
        victim = e.handle.lock();
      }
      id = next_id++;
      Entry entry;
      entry.source = remote.address();
      sessions.emplace(id, std::move(entry));
    }
    if (tls != nullptr) {
      auto s = std::make_shared<Session<TlsStream>>(TlsStream(std::move(socket), *tls), ctx, id);
      attach(id, s);
      s->start();
    } else {
      auto s = std::make_shared<Session<PlainStream>>(std::move(socket), ctx, id);
      attach(id, s);
      s->start();
    }
    if (victim) {
      ++ctx->metrics->connections_evicted;
      victim->displace({});
    }
  }

  void attach(std::uint64_t id, const std::shared_ptr<SessionHandle>& s) {
    const std::lock_guard lock(mutex);
    if (auto it = sessions.find(id); it != sessions.end()) it->second.handle = s;
  }

  void tls_done(std::uint64_t id) {
    const std::lock_guard lock(mutex);
    if (auto it = sessions.find(id); it != sessions.end() && it->second.stage == Stage::kHandshake)
      it->second.stage = Stage::kAwaitHello;
  }

  Admission establish(std::uint64_t id, const std::string& device) {
    std::shared_ptr<SessionHandle> victim;
    {
      const std::lock_guard lock(mutex);
      const auto it = sessions.find(id);
      if (it == sessions.end() || it->second.displaced) return Admission::kServerFull;
      std::size_t established = 0;
      std::size_t of_device = 0;
      std::uint64_t oldest_of_device = 0;
      for (const auto& [other, e] : sessions) {
        if (e.displaced || e.stage != Stage::kEstablished) continue;
        ++established;
        if (e.device == device && of_device++ == 0) oldest_of_device = other;
      }
      if (established >= limits().max_connections) return Admission::kServerFull;
      const auto per_device = limits().max_sessions_per_device;
      if (per_device != 0 && of_device >= per_device) {
        if (limits().device_policy == DevicePolicy::kRefuseNew) return Admission::kDeviceFull;
        auto& old = sessions.at(oldest_of_device);
        old.displaced = true;
        victim = old.handle.lock();
      }
      it->second.stage = Stage::kEstablished;
      it->second.device = device;
    }
    if (victim) {
      ++ctx->metrics->connections_replaced;
      victim->displace(fmt::format("replaced by a newer session of device {} (at most {} a device)",
                                   device, limits().max_sessions_per_device));
    }
    return Admission::kAdmitted;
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

  std::size_t count(bool established) const {
    const std::lock_guard lock(mutex);
    std::size_t n = 0;
    for (const auto& [id, e] : sessions) {
      if (!e.displaced && (e.stage == Stage::kEstablished) == established) ++n;
    }
    return n;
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
  // Weak references: sessions may outlive the Server object during shutdown.
  const std::weak_ptr<State> weak(state_);
  state_->ctx->on_tls_done = [weak](std::uint64_t id) {
    if (auto s = weak.lock()) s->tls_done(id);
  };
  state_->ctx->establish = [weak](std::uint64_t id, const std::string& device) {
    auto s = weak.lock();
    return s ? s->establish(id, device) : Admission::kServerFull;
  };
  state_->ctx->on_closed = [weak](std::uint64_t id) {
    if (auto s = weak.lock()) s->closed(id);
  };
}

Server::~Server() {
  state_->acceptor.close();
}

void Server::listen(const tcp::endpoint& endpoint) {
  state_->acceptor.listen(endpoint);
}

unsigned short Server::port() const {
  return state_->acceptor.port();
}

void Server::start() {
  auto* metrics = state_->ctx->metrics;
  // Weak: the acceptor is the state's own member, so a strong reference would be a cycle.
  state_->acceptor.start(
      [weak = std::weak_ptr<State>(state_)](tcp::socket socket) {
        if (auto s = weak.lock()) s->admit(std::move(socket));
      },
      [metrics](const boost::system::error_code&) { ++metrics->accept_errors; });
}

void Server::drain(std::function<void()> on_drained) {
  std::vector<std::shared_ptr<SessionHandle>> live;
  bool already_empty = false;
  {
    const std::lock_guard lock(state_->mutex);
    state_->draining = true;
    for (auto& [id, e] : state_->sessions) {
      if (auto s = e.handle.lock()) live.push_back(std::move(s));
    }
    already_empty = state_->sessions.empty();
    if (!already_empty) state_->on_drained = std::move(on_drained);
  }
  state_->acceptor.close();
  for (auto& s : live) s->drain();
  if (already_empty && on_drained) asio::post(state_->io, std::move(on_drained));
}

std::size_t Server::open_sessions() const {
  const std::lock_guard lock(state_->mutex);
  return state_->sessions.size();
}

std::size_t Server::pending_sessions() const {
  return state_->count(false);
}

std::size_t Server::established_sessions() const {
  return state_->count(true);
}

}  // namespace edgegrasp::server::net
