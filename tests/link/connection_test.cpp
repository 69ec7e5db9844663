// The blocking Connection (the client of the tests, tools and the demo) against a scripted
// plaintext server on loopback: each test's server runs one script on the one connection it
// accepts, speaking SPEC.md through the protocol library only.
#include "edgegrasp/link/connection.hpp"

#include <gtest/gtest.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <functional>
#include <optional>
#include <stdexcept>
#include <thread>
#include <variant>
#include <vector>

#include "edgegrasp/protocol/encoder.hpp"
#include "edgegrasp/protocol/message_view.hpp"
#include "edgegrasp/protocol/parser.hpp"

namespace el = edgegrasp::link;
namespace ep = edgegrasp::protocol;
using namespace std::chrono_literals;

namespace {

// The server's side of one accepted connection: read whole messages, write messages.
class Peer {
 public:
  explicit Peer(int fd) : fd_(fd) {}
  // The next message, or nullopt when the client closed or the stream is corrupt.
  std::optional<ep::Envelope> read() {
    std::vector<std::uint8_t> buf(4096);
    while (true) {
      while (!pending_.empty()) {
        std::span<const std::uint8_t> in(pending_);
        const auto ev = parser_.next(in);
        const auto used = pending_.size() - in.size();
        if (ev.kind == ep::ParseEvent::Kind::kMessage) {
          auto env = ep::to_owned(parser_.message());
          pending_.erase(pending_.begin(), pending_.begin() + static_cast<std::ptrdiff_t>(used));
          return env;
        }
        pending_.erase(pending_.begin(), pending_.begin() + static_cast<std::ptrdiff_t>(used));
        if (ev.kind == ep::ParseEvent::Kind::kError) return std::nullopt;
      }
      const auto n = ::recv(fd_, buf.data(), buf.size(), 0);
      if (n <= 0) return std::nullopt;
      pending_.assign(buf.begin(), buf.begin() + n);
    }
  }
  void write(std::uint32_t seq, ep::Message m) {
    write_bytes(ep::encode(ep::Envelope{seq, std::move(m)}));
  }
  void write_bytes(const std::vector<std::uint8_t>& bytes) {
    std::size_t off = 0;
    while (off < bytes.size()) {
      const auto n = ::send(fd_, bytes.data() + off, bytes.size() - off, MSG_NOSIGNAL);
      if (n <= 0) return;
      off += static_cast<std::size_t>(n);
    }
  }

 private:
  int fd_;
  ep::Parser parser_;
  std::vector<std::uint8_t> pending_;
};

// Listens on 127.0.0.1 (a port of the kernel's choosing), accepts one connection, runs `script`
// on it, then closes it.
class ScriptedServer {
 public:
  explicit ScriptedServer(std::function<void(Peer&)> script) {
    listen_fd_ = ::socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in addr{};
    addr.sin_family = AF_INET;
    addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    if (::bind(listen_fd_, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0 ||
        ::listen(listen_fd_, 1) != 0) {
      throw std::runtime_error("cannot listen on loopback");
    }
    socklen_t len = sizeof addr;
    ::getsockname(listen_fd_, reinterpret_cast<sockaddr*>(&addr), &len);
    port_ = ntohs(addr.sin_port);
    thread_ = std::thread([this, script = std::move(script)] {
      const int fd = accept_one();
      if (fd < 0) return;
      Peer peer(fd);
      script(peer);
      ::close(fd);
    });
  }
  ~ScriptedServer() {
    stop_ = true;  // ends an accept still waiting, once the backlog is empty
    if (thread_.joinable()) thread_.join();
    ::close(listen_fd_);
  }
  std::uint16_t port() const { return port_; }

 private:
  // Waits for a connection in slices of 20 ms; once stop_ is set it still takes a connection
  // already in the backlog (a client that connected, sent and closed before this thread ran,
  // as happens on a loaded machine), and gives up only when there is none.
  int accept_one() {
    while (true) {
      const bool last_try = stop_;
      pollfd p{listen_fd_, POLLIN, 0};
      if (::poll(&p, 1, last_try ? 0 : 20) > 0) return ::accept(listen_fd_, nullptr, nullptr);
      if (last_try) return -1;
    }
  }

  int listen_fd_ = -1;
  std::uint16_t port_ = 0;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

el::ConnectionOptions plaintext(std::uint16_t port) {
  el::ConnectionOptions o;
  o.port = port;
  o.timeout = 2000ms;
  return o;
}

ep::Hello robot_hello() {
  ep::Hello h;
  h.device_id = "robot-1";
  h.schemes = ep::scheme_bit(ep::Scheme::kRaw);
  return h;
}

}  // namespace

// Given a server that records what arrives, send() numbers messages 1, 2, ... and the server
// reads exactly those messages with those numbers; an explicit envelope keeps its own seq.
TEST(Connection, Send_NumbersMessagesFromOneAndKeepsExplicitSeqs) {
  std::vector<ep::Envelope> got;
  {
    ScriptedServer server([&](Peer& p) {
      while (auto e = p.read()) got.push_back(*e);
    });
    el::Connection c(plaintext(server.port()));
    EXPECT_EQ(c.send(ep::Ping{11}), 1u);
    EXPECT_EQ(c.send(ep::Ping{22}), 2u);
    c.send(ep::Envelope{77, ep::Bye{}});
  }  // the Connection closes first, so the server's read loop ends
  ASSERT_EQ(got.size(), 3u);
  EXPECT_EQ(got[0].seq, 1u);
  EXPECT_EQ(std::get<ep::Ping>(got[0].message).sent_us, 11u);
  EXPECT_EQ(got[1].seq, 2u);
  EXPECT_EQ(std::get<ep::Ping>(got[1].message).sent_us, 22u);
  EXPECT_EQ(got[2].seq, 77u);
  EXPECT_TRUE(std::holds_alternative<ep::Bye>(got[2].message));
}

// Given a server that answers HELLO with HELLO_ACK, hello() sends the HELLO as given and returns
// the ACK's fields; the next message received is what the server sent after it.
TEST(Connection, Hello_ReturnsTheAckAndLeavesLaterMessagesToReceive) {
  std::optional<ep::Envelope> hello_seen;
  ScriptedServer server([&](Peer& p) {
    hello_seen = p.read();
    ep::HelloAck ack;
    ack.max_payload = 123456;
    ack.idle_timeout_ms = 30000;
    p.write(1, ack);
    p.write(2, ep::Pong{5, 6});
    p.read();  // until the client closes
  });
  el::Connection c(plaintext(server.port()));
  const auto ack = c.hello(robot_hello());
  EXPECT_EQ(ack.status, ep::ErrorCode::kOk);
  EXPECT_EQ(ack.max_payload, 123456u);
  EXPECT_EQ(ack.idle_timeout_ms, 30000u);
  const auto next = c.receive();
  ASSERT_TRUE(next);
  EXPECT_EQ(next->seq, 2u);
  ASSERT_TRUE(std::holds_alternative<ep::Pong>(next->message));
  EXPECT_EQ(std::get<ep::Pong>(next->message), (ep::Pong{5, 6}));
  ASSERT_TRUE(hello_seen);
  ASSERT_TRUE(std::holds_alternative<ep::Hello>(hello_seen->message));
  EXPECT_EQ(std::get<ep::Hello>(hello_seen->message), robot_hello());
}

// Given a server that answers HELLO with something other than HELLO_ACK, hello() throws.
TEST(Connection, Hello_AnythingButAnAckThrows) {
  ScriptedServer server([](Peer& p) {
    p.read();
    p.write(1, ep::Pong{1, 2});
    p.read();
  });
  el::Connection c(plaintext(server.port()));
  EXPECT_THROW(c.hello(robot_hello()), el::LinkError);
}

// Given a server that closes after accepting, receive() reports the close as nullopt.
TEST(Connection, Receive_ServerCloseIsNullopt) {
  ScriptedServer server([](Peer&) {});
  el::Connection c(plaintext(server.port()));
  EXPECT_FALSE(c.receive(2000ms));
}

// Given a server that stays silent, receive() with a 100 ms timeout throws after about 100 ms,
// not before and not after the connection's own 2 s.
TEST(Connection, Receive_SilenceThrowsAfterTheTimeout) {
  ScriptedServer server([](Peer& p) { p.read(); });
  el::Connection c(plaintext(server.port()));
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_THROW(c.receive(100ms), el::LinkError);
  const auto took = std::chrono::steady_clock::now() - t0;
  EXPECT_GE(took, 100ms);
  EXPECT_LT(took, 1500ms);
}

// Given a server that sends one good message and then bytes that are not the protocol, the first
// receive() returns the message and the next throws instead of returning garbage.
TEST(Connection, Receive_CorruptStreamThrows) {
  ScriptedServer server([](Peer& p) {
    p.write(1, ep::Pong{1, 2});
    p.write_bytes(std::vector<std::uint8_t>(64, 0xAB));
    p.read();
  });
  el::Connection c(plaintext(server.port()));
  const auto pong = c.receive();
  ASSERT_TRUE(pong);
  EXPECT_TRUE(std::holds_alternative<ep::Pong>(pong->message));
  EXPECT_THROW(c.receive(), el::LinkError);
}

// Given a port nothing listens on, the constructor throws LinkError (connection refused).
TEST(Connection, Connect_NothingListeningThrows) {
  std::uint16_t port = 0;
  {
    ScriptedServer probe([](Peer&) {});
    port = probe.port();
    el::Connection c(plaintext(port));  // lets the probe's script run and the server close
  }
  EXPECT_THROW(el::Connection c(plaintext(port)), el::LinkError);
}
