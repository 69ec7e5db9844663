#pragma once
// One blocking protocol connection with per-call timeouts: tests, tools and the demo drive the
// server through it step by step. Each call runs the connection's own io_context until its
// operation ends or the timeout passes (then the connection is closed and the call throws).
// The robot's long-running side, with reconnects, is RobotLink (robot_link.hpp).
#include <chrono>
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "edgegrasp/link/tls.hpp"
#include "edgegrasp/protocol/messages.hpp"

namespace edgegrasp::link {

struct ConnectionOptions {
  std::string host = "127.0.0.1";
  std::uint16_t port = 0;
  std::optional<TlsFiles> tls;            // nullopt: plaintext (a server started --insecure)
  std::string server_name = "localhost";  // checked against the server certificate's SAN
  std::chrono::milliseconds timeout{5000};
};

class LinkError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class Connection {
 public:
  explicit Connection(const ConnectionOptions& options);  // connects, handshakes; throws LinkError
  ~Connection();
  Connection(const Connection&) = delete;
  Connection& operator=(const Connection&) = delete;

  // Sends with the next sequence number (starting at 1); returns the seq used.
  std::uint32_t send(protocol::Message message);
  void send(const protocol::Envelope& envelope);         // explicit seq (out-of-order tests)
  void send_bytes(std::span<const std::uint8_t> bytes);  // anything, malformed included

  // The next message; nullopt when the server closed the connection. Throws LinkError on a
  // timeout or a corrupt stream.
  std::optional<protocol::Envelope> receive();
  std::optional<protocol::Envelope> receive(std::chrono::milliseconds timeout);

  // HELLO then the HELLO_ACK (throws when the server answers anything else).
  protocol::HelloAck hello(const protocol::Hello& hello);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace edgegrasp::link
