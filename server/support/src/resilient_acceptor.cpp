#include "edgegrasp/server/support/resilient_acceptor.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>
#include <boost/asio/post.hpp>
#include <boost/asio/steady_timer.hpp>
#include <boost/asio/strand.hpp>

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cerrno>
#include <chrono>

#include "edgegrasp/server/support/log_throttle.hpp"

namespace edgegrasp::server::support {

namespace asio = boost::asio;
using tcp = asio::ip::tcp;
using namespace std::chrono_literals;

namespace {
constexpr std::chrono::milliseconds kFirstBackoff{5};
constexpr std::chrono::milliseconds kMaxBackoff{1000};
}  // namespace

struct ResilientAcceptor::State : std::enable_shared_from_this<ResilientAcceptor::State> {
  State(asio::io_context& io_, std::string name_)
      : io(io_),
        acceptor(asio::make_strand(io_)),
        timer(acceptor.get_executor()),
        name(std::move(name_)) {
    reserve.fill(-1);
    acquire_reserve();
  }
  ~State() { release_reserve(); }
  State(const State&) = delete;
  State& operator=(const State&) = delete;

  asio::io_context& io;
  tcp::acceptor acceptor;
  asio::steady_timer timer;  // on the acceptor's strand
  const std::string name;
  OnSocket on_socket;
  OnError on_error;
  bool closed = false;  // strand-only
  std::chrono::milliseconds backoff = kFirstBackoff;
  LogThrottle log{1000ms};
  std::atomic<std::uint64_t> errors{0};
  // Descriptors held in reserve and let go when the process runs out, so that what follows an
  // EMFILE (the log line, the next accept, a sanitizer's own pipe) has descriptors to work with.
  std::array<int, 2> reserve{};

  void acquire_reserve() {
    for (auto& fd : reserve) {
      if (fd < 0) fd = ::open("/dev/null", O_RDONLY | O_CLOEXEC);
    }
  }
  void release_reserve() {
    for (auto& fd : reserve) {
      if (fd >= 0) ::close(std::exchange(fd, -1));
    }
  }

  void accept() {
    if (closed) return;
    acceptor.async_accept(
        asio::make_strand(io),
        [self = shared_from_this()](const boost::system::error_code& ec, tcp::socket socket) {
          self->on_accept(ec, std::move(socket));
        });
  }

  void on_accept(const boost::system::error_code& ec, tcp::socket socket) {
    // Out of descriptors: let the reserve go before anything else runs (even comparing error
    // categories or a sanitizer's checks may need a descriptor). value() is a plain read.
    if (ec && (ec.value() == EMFILE || ec.value() == ENFILE)) release_reserve();
    if (closed || !acceptor.is_open()) return;
    if (!ec) {
      backoff = kFirstBackoff;
      acquire_reserve();  // after a shortage; a no-op when held
      on_socket(std::move(socket));
      return accept();
    }
    ++errors;
    if (on_error) on_error(ec);
    const auto wait = backoff;
    backoff = std::min(backoff * 2, kMaxBackoff);
    if (const auto held_back = log.admit()) {
      spdlog::warn("{}: accept failed: {}; retrying in {} ms{}", name, ec.message(), wait.count(),
                   *held_back == 0 ? std::string()
                                   : fmt::format(" ({} similar lines held back)", *held_back));
    }
    timer.expires_after(wait);
    timer.async_wait([self = shared_from_this()](const boost::system::error_code& wait_ec) {
      if (!wait_ec) self->accept();
    });
  }
};

ResilientAcceptor::ResilientAcceptor(asio::io_context& io, std::string name)
    : state_(std::make_shared<State>(io, std::move(name))) {}

ResilientAcceptor::~ResilientAcceptor() {
  close();
}

void ResilientAcceptor::listen(const tcp::endpoint& endpoint) {
  auto& a = state_->acceptor;
  a.open(endpoint.protocol());
  a.set_option(asio::socket_base::reuse_address(true));
  a.bind(endpoint);
  a.listen(asio::socket_base::max_listen_connections);
}

unsigned short ResilientAcceptor::port() const {
  return state_->acceptor.local_endpoint().port();
}

void ResilientAcceptor::start(OnSocket on_socket, OnError on_error) {
  asio::post(state_->acceptor.get_executor(),
             [s = state_, f = std::move(on_socket), e = std::move(on_error)]() mutable {
               s->on_socket = std::move(f);
               s->on_error = std::move(e);
               s->accept();
             });
}

void ResilientAcceptor::close() {
  asio::post(state_->acceptor.get_executor(), [s = state_] {
    s->closed = true;
    s->on_socket = nullptr;  // releases what the callbacks hold
    s->on_error = nullptr;
    s->timer.cancel();
    boost::system::error_code ignored;
    s->acceptor.close(ignored);
  });
}

std::uint64_t ResilientAcceptor::accept_errors() const {
  return state_->errors.load();
}

}  // namespace edgegrasp::server::support
