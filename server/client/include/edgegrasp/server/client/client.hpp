#pragma once
// A blocking protocol client with per-call timeouts: the e2e tests', the demo's and the load
// generator's robot side. Each call runs the client's own io_context until its operation ends or
// the timeout passes (then the connection is closed and the call throws).
#include <chrono>
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "edgegrasp/protocol/messages.hpp"
#include "edgegrasp/server/net/tls_config.hpp"

namespace edgegrasp::server::client {

struct ClientOptions {
  std::string host = "127.0.0.1";
  std::uint16_t port = 0;
  std::optional<net::TlsFiles> tls;       // nullopt: plaintext (a server started --insecure)
  std::string server_name = "localhost";  // checked against the server certificate's SAN
  std::chrono::milliseconds timeout{5000};
};

class ClientError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class Client {
 public:
  explicit Client(const ClientOptions& options);  // connects (and handshakes); throws ClientError
  ~Client();
  Client(const Client&) = delete;
  Client& operator=(const Client&) = delete;

  // Sends with the next sequence number (starting at 1); returns the seq used.
  std::uint32_t send(protocol::Message message);
  void send(const protocol::Envelope& envelope);         // explicit seq (out-of-order tests)
  void send_bytes(std::span<const std::uint8_t> bytes);  // anything, malformed included

  // The next message; nullopt when the server closed the connection. Throws ClientError on a
  // timeout or a corrupt stream.
  std::optional<protocol::Envelope> receive();
  std::optional<protocol::Envelope> receive(std::chrono::milliseconds timeout);

  // HELLO then the HELLO_ACK (throws when the server answers anything else).
  protocol::HelloAck hello(const protocol::Hello& hello);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace edgegrasp::server::client
