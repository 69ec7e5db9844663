// RobotLink against a small protocol server written here on plain POSIX sockets (it speaks
// SPEC.md through the protocol library only), so each test controls exactly what the server does:
// answer, hold answers back, go silent, close, come back.
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <mutex>
#include <thread>
#include <vector>

#include "edgegrasp/link/backoff.hpp"
#include "edgegrasp/link/robot_link.hpp"
#include "edgegrasp/protocol/encoder.hpp"
#include "edgegrasp/protocol/parser.hpp"

namespace el = edgegrasp::link;
namespace ep = edgegrasp::protocol;
using namespace std::chrono_literals;

namespace {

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

ep::Frame raw_frame() {
  ep::Frame f;
  f.scheme = ep::Scheme::kRaw;
  f.channels = 3;
  f.height = f.image_height = 2;
  f.width = f.image_width = 2;
  f.scale = 1.0f / 255.0f;
  f.data.assign(12, 7);
  return f;
}

el::LinkOptions options(std::uint16_t port) {
  el::LinkOptions o;
  o.port = port;
  o.hello.device_id = "robot-1";
  o.hello.schemes = ep::scheme_bit(ep::Scheme::kRaw);
  o.ping_period = 50ms;
  o.silence_timeout = 600ms;
  o.backoff = {20ms, 200ms, 2.0};
  o.jitter_seed = 1;
  return o;
}

// Waits for an event of `kind`, skipping others; nullopt after `limit`.
std::optional<el::LinkEvent> wait_for(el::RobotLink& link, el::LinkEvent::Kind kind,
                                      std::chrono::milliseconds limit = 3000ms) {
  const auto until = std::chrono::steady_clock::now() + limit;
  while (std::chrono::steady_clock::now() < until) {
    auto e = link.next_event(50ms);
    if (e && e->kind == kind) return e;
  }
  return std::nullopt;
}

}  // namespace

TEST(Backoff, Next_GrowsExponentiallyWithinEqualJitterAndCaps) {
  el::Backoff b({100ms, 1000ms, 2.0}, 42);
  const std::int64_t nominal[] = {100, 200, 400, 800, 1000, 1000};
  for (auto n : nominal) {
    const auto d = b.next().count();
    EXPECT_GE(d, n / 2);
    EXPECT_LE(d, n);
  }
  b.reset();
  EXPECT_LE(b.next().count(), 100);
}

TEST(Backoff, Next_TwoSeedsDoNotMoveInLockStep) {
  el::Backoff a({100ms, 5000ms, 2.0}, 1), b({100ms, 5000ms, 2.0}, 2);
  int same = 0;
  for (int i = 0; i < 8; ++i) same += a.next() == b.next() ? 1 : 0;
  EXPECT_LT(same, 8);
}

// Given a server, when a frame is sent, then it is written, answered with its own seq, and the
// RTT from PING/PONG is reported.
TEST(RobotLink, Send_FrameAnsweredAndRttMeasured) {
  TinyServer server;
  el::RobotLink link(options(server.port()));
  const auto up = wait_for(link, el::LinkEvent::Kind::kConnected);
  ASSERT_TRUE(up);
  EXPECT_EQ(up->epoch, 1u);
  EXPECT_EQ(link.max_payload(), 4u << 20);
  const auto id = link.send(raw_frame());
  ASSERT_TRUE(id);
  std::optional<el::LinkEvent> written, answer, rtt;
  const auto until = std::chrono::steady_clock::now() + 3s;
  while ((!written || !answer || !rtt) && std::chrono::steady_clock::now() < until) {
    auto e = link.next_event(50ms);
    if (!e) continue;
    if (e->kind == el::LinkEvent::Kind::kWritten) written = e;
    if (e->kind == el::LinkEvent::Kind::kGrasps) answer = e;
    if (e->kind == el::LinkEvent::Kind::kRtt) rtt = e;
  }
  ASSERT_TRUE(written && answer && rtt);
  EXPECT_EQ(written->frame, *id);
  EXPECT_EQ(written->bytes, 24u + 32u + 12u);  // header + FRAME fields + data
  ASSERT_TRUE(written->tcp);
  EXPECT_EQ(answer->frame, *id);
  EXPECT_EQ(answer->seq, written->seq);
  EXPECT_EQ(answer->grasps.grasps.size(), 1u);
  EXPECT_GT(rtt->rtt.count(), 0);
  EXPECT_EQ(server.frame_seqs(), std::vector<std::uint32_t>{written->seq});
  link.close(1000ms);
}

// Given no server yet, then send refuses; when the server starts on that port, the link connects
// by itself (backoff) and frames flow.
TEST(RobotLink, Connect_RetriesUntilTheServerAppears) {
  std::uint16_t port = 0;
  {
    TinyServer probe;  // find a free port, then free it
    port = probe.port();
  }
  el::RobotLink link(options(port));
  std::this_thread::sleep_for(150ms);
  EXPECT_FALSE(link.connected());
  EXPECT_FALSE(link.send(raw_frame()));
  EXPECT_GE(link.stats().failures, 1u);
  TinyServer server(port);
  ASSERT_TRUE(wait_for(link, el::LinkEvent::Kind::kConnected));
  ASSERT_TRUE(link.send(raw_frame()));
  EXPECT_TRUE(wait_for(link, el::LinkEvent::Kind::kGrasps));
}

// Given no server, then every failed attempt is an event with its reason, its number in the run
// of failures and the back-off before the next; the numbers restart after a connection worked.
TEST(RobotLink, ConnectFailed_OneEventPerAttemptWithReasonAndBackoff) {
  std::uint16_t port = 0;
  {
    TinyServer probe;
    port = probe.port();
  }
  el::RobotLink link(options(port));
  std::vector<el::LinkEvent> failed;
  const auto until = std::chrono::steady_clock::now() + 3s;
  while (failed.size() < 3 && std::chrono::steady_clock::now() < until) {
    if (auto e = link.next_event(50ms); e && e->kind == el::LinkEvent::Kind::kConnectFailed) {
      failed.push_back(*e);
    }
  }
  ASSERT_EQ(failed.size(), 3U);
  for (std::size_t i = 0; i < failed.size(); ++i) {
    EXPECT_EQ(failed[i].attempt, i + 1);
    EXPECT_NE(failed[i].detail.find("refused"), std::string::npos) << failed[i].detail;
    EXPECT_GE(failed[i].retry_in, 10ms);  // equal jitter: at least half of the 20 ms base
    EXPECT_LE(failed[i].retry_in, 200ms);
  }
  TinyServer server(port);
  ASSERT_TRUE(wait_for(link, el::LinkEvent::Kind::kConnected));
  EXPECT_EQ(link.stats().connects, 1U);
}

// Given frames the server holds back, when the connection drops and a new one is made, then the
// answers the old connection owed are never delivered, and frames on the new one are answered.
TEST(RobotLink, Reconnect_NoAnswerFromBeforeTheReconnectIsDelivered) {
  std::uint16_t port = 0;
  std::optional<el::FrameId> old_frame;
  auto link_options = options(0);
  std::unique_ptr<el::RobotLink> link;
  {
    TinyServer server;
    port = server.port();
    link_options.port = port;
    link = std::make_unique<el::RobotLink>(link_options);
    ASSERT_TRUE(wait_for(*link, el::LinkEvent::Kind::kConnected));
    server.set_mode(TinyServer::Mode::kHoldAnswers);
    old_frame = link->send(raw_frame());
    ASSERT_TRUE(old_frame);
    ASSERT_TRUE(wait_for(*link, el::LinkEvent::Kind::kWritten));
  }  // the server goes away with the answer unsent
  ASSERT_TRUE(wait_for(*link, el::LinkEvent::Kind::kDisconnected));
  TinyServer server(port);
  const auto up = wait_for(*link, el::LinkEvent::Kind::kConnected);
  ASSERT_TRUE(up);
  EXPECT_EQ(up->epoch, 2u);
  const auto fresh = link->send(raw_frame());
  ASSERT_TRUE(fresh);
  const auto answer = wait_for(*link, el::LinkEvent::Kind::kGrasps);
  ASSERT_TRUE(answer);
  EXPECT_EQ(answer->frame, *fresh);
  EXPECT_EQ(answer->epoch, 2u);
  EXPECT_NE(answer->frame, *old_frame);
}

// Given a server that stops answering anything (no FIN), when the silence timeout passes, then
// the link gives the connection up and reconnects.
TEST(RobotLink, Silence_ServerThatStopsAnsweringIsDroppedAndReconnected) {
  TinyServer server;
  el::RobotLink link(options(server.port()));
  ASSERT_TRUE(wait_for(link, el::LinkEvent::Kind::kConnected));
  server.set_mode(TinyServer::Mode::kSilent);
  const auto t0 = std::chrono::steady_clock::now();
  const auto down = wait_for(link, el::LinkEvent::Kind::kDisconnected, 3000ms);
  ASSERT_TRUE(down);
  EXPECT_GE(std::chrono::steady_clock::now() - t0, 500ms);
  EXPECT_NE(down->detail.find("no answer"), std::string::npos) << down->detail;
}

// Given a slow uplink (frames waiting), when more frames are queued than allowed, then the oldest
// waiting ones are dropped and reported, and the newest is sent.
TEST(RobotLink, Queue_OldestWaitingFrameDroppedWhenFull) {
  TinyServer server;
  auto o = options(server.port());
  o.max_queued_frames = 1;
  el::RobotLink link(o);
  ASSERT_TRUE(wait_for(link, el::LinkEvent::Kind::kConnected));
  std::vector<el::FrameId> ids;
  for (int i = 0; i < 50; ++i) ids.push_back(*link.send(raw_frame()));
  int written = 0, dropped = 0;
  bool last_written = false;
  const auto until = std::chrono::steady_clock::now() + 3s;
  while (written + dropped < 50 && std::chrono::steady_clock::now() < until) {
    auto e = link.next_event(50ms);
    if (!e) continue;
    if (e->kind == el::LinkEvent::Kind::kWritten) {
      ++written;
      last_written |= e->frame == ids.back();
    }
    if (e->kind == el::LinkEvent::Kind::kDropped) ++dropped;
  }
  EXPECT_EQ(written + dropped, 50);
  EXPECT_TRUE(last_written);
  EXPECT_EQ(link.stats().frames_dropped, static_cast<std::uint64_t>(dropped));
}

// Given frames in flight, when the robot closes with a drain time, then it says BYE after them and
// still receives their answers.
TEST(RobotLink, Close_ByeAfterFramesAndTheirAnswersArrive) {
  TinyServer server;
  el::RobotLink link(options(server.port()));
  ASSERT_TRUE(wait_for(link, el::LinkEvent::Kind::kConnected));
  server.set_mode(TinyServer::Mode::kHoldAnswers);
  const auto id = link.send(raw_frame());
  ASSERT_TRUE(id);
  ASSERT_TRUE(wait_for(link, el::LinkEvent::Kind::kWritten));
  link.close(2000ms);
  const auto answer = wait_for(link, el::LinkEvent::Kind::kGrasps, 500ms);
  ASSERT_TRUE(answer);
  EXPECT_EQ(answer->frame, *id);
  EXPECT_FALSE(link.send(raw_frame()));
}

// Given an answer that arrived but was not yet taken, when the link reconnects before the robot
// takes it, then next_event drops it (counted as stale) instead of returning it.
TEST(RobotLink, Reconnect_AnswerWaitingInTheQueueIsDroppedAsStale) {
  std::uint16_t port = 0;
  std::unique_ptr<el::RobotLink> link;
  {
    TinyServer server;
    port = server.port();
    link = std::make_unique<el::RobotLink>(options(port));
    ASSERT_TRUE(wait_for(*link, el::LinkEvent::Kind::kConnected));
    ASSERT_TRUE(link->send(raw_frame()));
    // The answer arrives; the test does not take it.
    const auto until = std::chrono::steady_clock::now() + 3s;
    while (server.frames() < 1 && std::chrono::steady_clock::now() < until) {
      std::this_thread::sleep_for(5ms);
    }
    std::this_thread::sleep_for(100ms);
  }
  TinyServer server(port);
  const auto until = std::chrono::steady_clock::now() + 3s;
  while (link->epoch() < 2 && std::chrono::steady_clock::now() < until) {
    std::this_thread::sleep_for(5ms);
  }
  ASSERT_EQ(link->epoch(), 2u);
  const auto drain_until = std::chrono::steady_clock::now() + 300ms;
  while (std::chrono::steady_clock::now() < drain_until) {  // PONGs keep coming: bounded
    if (auto e = link->next_event(20ms)) {
      EXPECT_NE(e->kind, el::LinkEvent::Kind::kGrasps) << "frame " << e->frame;
    }
  }
  EXPECT_EQ(link->stats().stale_answers, 1u);
}

// Given three frames in flight, when the server answers only the newest (it dropped the older two:
// latest frame wins), then the link reports the older two as dropped at once, so the robot does
// not wait for answers that will never come.
TEST(RobotLink, Answer_OlderFramesTheServerSkippedAreReportedDropped) {
  TinyServer server;
  el::RobotLink link(options(server.port()));
  ASSERT_TRUE(wait_for(link, el::LinkEvent::Kind::kConnected));
  server.set_mode(TinyServer::Mode::kHoldAnswers);
  std::vector<el::FrameId> ids;
  for (int i = 0; i < 3; ++i) ids.push_back(*link.send(raw_frame()));
  const auto until_written = std::chrono::steady_clock::now() + 3s;
  while (server.frames() < 3 && std::chrono::steady_clock::now() < until_written) {
    std::this_thread::sleep_for(5ms);
  }
  server.release_held(/*latest_only=*/true);
  std::vector<el::FrameId> dropped;
  std::optional<el::LinkEvent> answer;
  const auto until = std::chrono::steady_clock::now() + 3s;
  while (!answer && std::chrono::steady_clock::now() < until) {
    auto e = link.next_event(50ms);
    if (!e) continue;
    if (e->kind == el::LinkEvent::Kind::kDropped) dropped.push_back(e->frame);
    if (e->kind == el::LinkEvent::Kind::kGrasps) answer = e;
  }
  ASSERT_TRUE(answer);
  EXPECT_EQ(answer->frame, ids[2]);
  EXPECT_EQ(dropped, (std::vector<el::FrameId>{ids[0], ids[1]}));
}
