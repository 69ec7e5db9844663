#pragma once
// A TCP listener that keeps accepting whatever the kernel says. A failed accept (out of
// descriptors, EMFILE/ENFILE, or memory, or a connection aborted in the backlog) is logged at most
// once a second with a count of the ones held back, then the acceptor waits (5 ms, doubling to
// 1 s, back to 5 ms after the next success) and accepts again: it never spins and never stops on
// its own. Only close() stops it. Both of the server's listeners (robots, metrics) use it.
#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>

namespace edgegrasp::server::support {

class ResilientAcceptor {
 public:
  using OnSocket = std::function<void(boost::asio::ip::tcp::socket)>;
  using OnError = std::function<void(const boost::system::error_code&)>;

  // `name` goes into log lines ("robots' port", "metrics port").
  ResilientAcceptor(boost::asio::io_context& io, std::string name);
  ~ResilientAcceptor();
  ResilientAcceptor(const ResilientAcceptor&) = delete;
  ResilientAcceptor& operator=(const ResilientAcceptor&) = delete;

  void listen(const boost::asio::ip::tcp::endpoint& endpoint);  // throws system_error
  [[nodiscard]] unsigned short port() const;
  // Accepts until close(); each socket goes to `on_socket` on a strand of its own. `on_error`
  // (optional) sees every failed accept, e.g. to count it.
  void start(OnSocket on_socket, OnError on_error = {});
  void close();  // thread-safe, idempotent; a pending back-off wait is cancelled
  [[nodiscard]] std::uint64_t accept_errors() const;

  struct State;

 private:
  std::shared_ptr<State> state_;
};

}  // namespace edgegrasp::server::support
