#include "edgegrasp/link/connection.hpp"

#include <boost/asio/connect.hpp>
#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/read.hpp>
#include <boost/asio/ssl.hpp>
#include <boost/asio/write.hpp>

#include "edgegrasp/protocol/encoder.hpp"
#include "edgegrasp/protocol/parser.hpp"

namespace edgegrasp::link {

namespace asio = boost::asio;
using tcp = asio::ip::tcp;
using TlsStream = asio::ssl::stream<tcp::socket>;

struct Connection::Impl {
  asio::io_context io;
  std::optional<asio::ssl::context> tls_ctx;
  std::unique_ptr<TlsStream> tls;
  std::unique_ptr<tcp::socket> plain;
  std::chrono::milliseconds timeout;
  protocol::Parser parser{protocol::Limits{protocol::kMaxPayloadCeiling}};
  std::vector<std::uint8_t> pending;  // received, not yet parsed
  std::size_t pending_offset = 0;
  std::uint32_t seq = 0;
  bool eof = false;

  tcp::socket& socket() { return tls ? tls->next_layer() : *plain; }

  // Runs io until `done` or the timeout; on timeout closes the socket (cancelling the op).
  template <class Start>
  boost::system::error_code run(std::chrono::milliseconds limit, Start&& start) {
    bool done = false;
    boost::system::error_code result;
    start([&](const boost::system::error_code& ec, auto&&...) {
      done = true;
      result = ec;
    });
    io.restart();
    io.run_for(limit);
    if (!done) {
      boost::system::error_code ignored;
      socket().close(ignored);
      io.restart();
      io.run();  // lets the cancelled operation complete
      throw LinkError("timed out after " + std::to_string(limit.count()) + " ms");
    }
    return result;
  }

  void write(std::span<const std::uint8_t> bytes) {
    const auto ec = run(timeout, [&](auto&& handler) {
      if (tls) {
        asio::async_write(*tls, asio::buffer(bytes.data(), bytes.size()), handler);
      } else {
        asio::async_write(*plain, asio::buffer(bytes.data(), bytes.size()), handler);
      }
    });
    if (ec) throw LinkError("write: " + ec.message());
  }
};

Connection::Connection(const ConnectionOptions& options) : impl_(std::make_unique<Impl>()) {
  auto& d = *impl_;
  d.timeout = options.timeout;
  tcp::resolver resolver(d.io);
  boost::system::error_code ec;
  const auto endpoints = resolver.resolve(options.host, std::to_string(options.port), ec);
  if (ec) throw LinkError("resolve " + options.host + ": " + ec.message());
  if (options.tls) {
    try {
      d.tls_ctx.emplace(make_client_tls_context(*options.tls));
    } catch (const std::exception& e) {
      throw LinkError(e.what());
    }
    d.tls = std::make_unique<TlsStream>(d.io, *d.tls_ctx);
    verify_server_name(*d.tls, options.server_name);
  } else {
    d.plain = std::make_unique<tcp::socket>(d.io);
  }
  ec = d.run(d.timeout, [&](auto&& handler) {
    asio::async_connect(
        d.socket(), endpoints,
        [handler](const boost::system::error_code& e, const tcp::endpoint&) { handler(e); });
  });
  if (ec) throw LinkError("connect: " + ec.message());
  d.socket().set_option(tcp::no_delay(true));
  if (d.tls) {
    ec = d.run(d.timeout, [&](auto&& handler) {
      d.tls->async_handshake(asio::ssl::stream_base::client, handler);
    });
    if (ec) throw LinkError("TLS handshake: " + ec.message());
  }
}

Connection::~Connection() = default;

std::uint32_t Connection::send(protocol::Message message) {
  const auto seq = ++impl_->seq;
  send(protocol::Envelope{seq, std::move(message)});
  return seq;
}

void Connection::send(const protocol::Envelope& envelope) {
  impl_->seq = std::max(impl_->seq, envelope.seq);
  const auto bytes = protocol::encode(envelope);
  impl_->write(bytes);
}

void Connection::send_bytes(std::span<const std::uint8_t> bytes) {
  impl_->write(bytes);
}

std::optional<protocol::Envelope> Connection::receive() {
  return receive(impl_->timeout);
}

std::optional<protocol::Envelope> Connection::receive(std::chrono::milliseconds timeout) {
  auto& d = *impl_;
  std::array<std::uint8_t, 16 * 1024> chunk{};
  for (;;) {
    std::span<const std::uint8_t> in(d.pending.data() + d.pending_offset,
                                     d.pending.size() - d.pending_offset);
    const auto before = in.size();
    auto event = d.parser.next(in);
    d.pending_offset += before - in.size();
    if (event.kind == protocol::ParseEvent::Kind::kMessage) {
      return protocol::to_owned(d.parser.message());
    }
    if (event.kind == protocol::ParseEvent::Kind::kError) {
      throw LinkError("corrupt stream from server: " + event.detail);
    }
    if (d.eof) return std::nullopt;
    std::size_t got = 0;
    const auto ec = d.run(timeout, [&](auto&& handler) {
      auto on_read = [&got, handler](const boost::system::error_code& e, std::size_t n) {
        got = n;
        handler(e);
      };
      if (d.tls) {
        d.tls->async_read_some(asio::buffer(chunk), on_read);
      } else {
        d.plain->async_read_some(asio::buffer(chunk), on_read);
      }
    });
    d.pending.erase(d.pending.begin(),
                    d.pending.begin() + static_cast<std::ptrdiff_t>(d.pending_offset));
    d.pending_offset = 0;
    d.pending.insert(d.pending.end(), chunk.begin(),
                     chunk.begin() + static_cast<std::ptrdiff_t>(got));
    if (ec) {
      // The server closes without a TLS close_notify after BYE or ERROR: EOF either way.
      if (ec == asio::error::eof || ec == asio::ssl::error::stream_truncated ||
          ec == asio::error::connection_reset) {
        d.eof = true;
        continue;
      }
      throw LinkError("read: " + ec.message());
    }
  }
}

protocol::HelloAck Connection::hello(const protocol::Hello& hello) {
  send(hello);
  auto reply = receive();
  if (!reply) throw LinkError("server closed the connection instead of HELLO_ACK");
  if (auto* ack = std::get_if<protocol::HelloAck>(&reply->message)) return *ack;
  if (auto* error = std::get_if<protocol::Error>(&reply->message)) {
    throw LinkError("server sent ERROR " + std::string(protocol::to_string(error->code)) + ": " +
                    error->text);
  }
  throw LinkError("expected HELLO_ACK, got " +
                  std::string(protocol::to_string(protocol::type_of(reply->message))));
}

}  // namespace edgegrasp::link
