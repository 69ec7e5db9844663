#pragma once
// A small protocol server on plain POSIX sockets for the link tests (it speaks SPEC.md through the
// protocol library only), so each test controls exactly what the server does: answer, hold
// answers back, go silent, close, come back.
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdint>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <thread>
#include <vector>

#include "edgegrasp/link/robot_link.hpp"
#include "edgegrasp/protocol/encoder.hpp"
#include "edgegrasp/protocol/parser.hpp"

namespace edgegrasp::link::test {

namespace ep = edgegrasp::protocol;

// One listening socket on 127.0.0.1; serves one connection at a time on its own thread.
class TinyServer {
 public:
  enum class Mode { kAnswer, kHoldAnswers, kSilent };

  explicit TinyServer(std::uint16_t port = 0) { listen_on(port); }
  ~TinyServer() { stop(); }

  std::uint16_t port() const { return port_; }
  void set_mode(Mode m) { mode_ = m; }
  int connections() const { return connections_; }
  int frames() const { return frames_; }
  std::vector<std::uint32_t> frame_seqs() {
    std::lock_guard lock(mutex_);
    return seqs_;
  }
  // Answers the frames held back (kHoldAnswers) on the current connection, if it is still open;
  // with `latest_only`, only the newest, as a server does that dropped the older (latest wins).
  void release_held(bool latest_only = false) {
    latest_only_ = latest_only;
    release_ = true;
  }

  void stop() {
    stopping_ = true;
    if (listen_fd_ >= 0) {
      ::shutdown(listen_fd_, SHUT_RDWR);
      ::close(listen_fd_);
      listen_fd_ = -1;
    }
    if (thread_.joinable()) thread_.join();
  }

 private:
  void listen_on(std::uint16_t port) {
    listen_fd_ = ::socket(AF_INET, SOCK_STREAM, 0);
    int one = 1;
    ::setsockopt(listen_fd_, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
    sockaddr_in addr{};
    addr.sin_family = AF_INET;
    addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    addr.sin_port = htons(port);
    if (::bind(listen_fd_, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) {
      throw std::runtime_error("bind failed");
    }
    ::listen(listen_fd_, 4);
    socklen_t len = sizeof addr;
    ::getsockname(listen_fd_, reinterpret_cast<sockaddr*>(&addr), &len);
    port_ = ntohs(addr.sin_port);
    thread_ = std::thread([this] { serve(); });
  }

  static void write_all(int fd, const std::vector<std::uint8_t>& bytes) {
    std::size_t off = 0;
    while (off < bytes.size()) {
      const auto n = ::send(fd, bytes.data() + off, bytes.size() - off, MSG_NOSIGNAL);
      if (n <= 0) return;
      off += static_cast<std::size_t>(n);
    }
  }

  void serve() {
    while (!stopping_) {
      const int fd = ::accept(listen_fd_, nullptr, nullptr);
      if (fd < 0) return;
      ++connections_;
      session(fd);
      ::close(fd);
    }
  }

  void session(int fd) {
    ep::Parser parser;
    std::uint32_t out_seq = 0;
    std::vector<std::uint32_t> held;
    std::vector<std::uint8_t> buf(64 * 1024);
    timeval tv{0, 20000};  // 20 ms reads, so held answers and stop() are handled promptly
    ::setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
    auto reply = [&](ep::Message m) { write_all(fd, ep::encode(ep::Envelope{++out_seq, m})); };
    auto answer = [&](std::uint32_t seq) {
      ep::Grasps g;
      g.frame_seq = seq;
      g.grasps.push_back(ep::Grasp{});
      reply(g);
    };
    while (!stopping_) {
      if (release_.exchange(false)) {
        if (latest_only_ && !held.empty()) held.erase(held.begin(), held.end() - 1);
        for (auto s : held) answer(s);
        held.clear();
      }
      const auto n = ::recv(fd, buf.data(), buf.size(), 0);
      if (n == 0) return;
      if (n < 0) continue;  // timeout
      std::span<const std::uint8_t> in(buf.data(), static_cast<std::size_t>(n));
      while (!in.empty()) {
        const auto ev = parser.next(in);
        if (ev.kind != ep::ParseEvent::Kind::kMessage) {
          if (ev.kind == ep::ParseEvent::Kind::kError) return;
          break;
        }
        const auto& env = parser.message();
        if (std::holds_alternative<ep::HelloView>(env.message)) {
          ep::HelloAck ack;
          ack.max_payload = 4u << 20;
          reply(ack);
        } else if (std::holds_alternative<ep::FrameView>(env.message)) {
          ++frames_;
          {
            std::lock_guard lock(mutex_);
            seqs_.push_back(env.seq);
          }
          if (mode_ == Mode::kAnswer) answer(env.seq);
          if (mode_ == Mode::kHoldAnswers) held.push_back(env.seq);
        } else if (const auto* ping = std::get_if<ep::Ping>(&env.message)) {
          if (mode_ != Mode::kSilent) reply(ep::Pong{ping->sent_us, 0});
        } else if (std::holds_alternative<ep::Bye>(env.message)) {
          for (auto s : held) answer(s);
          reply(ep::Bye{});
          return;
        }
      }
    }
  }

  int listen_fd_ = -1;
  std::uint16_t port_ = 0;
  std::thread thread_;
  std::atomic<bool> stopping_{false};
  std::atomic<Mode> mode_{Mode::kAnswer};
  std::atomic<bool> release_{false};
  std::atomic<bool> latest_only_{false};
  std::atomic<int> connections_{0}, frames_{0};
  std::mutex mutex_;
  std::vector<std::uint32_t> seqs_;
};

// Waits for an event of `kind` from `link`, skipping others; nullopt after `limit`.
inline std::optional<LinkEvent> wait_for(
    RobotLink& link, LinkEvent::Kind kind,
    std::chrono::milliseconds limit = std::chrono::seconds(3)) {
  const auto until = std::chrono::steady_clock::now() + limit;
  while (std::chrono::steady_clock::now() < until) {
    auto e = link.next_event(std::chrono::milliseconds(50));
    if (e && e->kind == kind) return e;
  }
  return std::nullopt;
}

}  // namespace edgegrasp::link::test
