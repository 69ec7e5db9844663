// The robots' port end to end inside one process: a real Server (TLS 1.3, mutual auth) with a
// fake FrameProcessor, and the real protocol client.
#include <gtest/gtest.h>

#include <atomic>
#include <boost/asio/connect.hpp>
#include <boost/asio/io_context.hpp>
#include <boost/asio/read.hpp>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <deque>
#include <fstream>
#include <future>
#include <mutex>
#include <thread>

#include "edgegrasp/link/connection.hpp"
#include "edgegrasp/server/net/server.hpp"
#include "edgegrasp/server/net/tls_config.hpp"
#include "edgegrasp/test_support/test_pki.hpp"

namespace asio = boost::asio;
namespace ep = edgegrasp::protocol;
namespace en = edgegrasp::server::net;
namespace el = edgegrasp::link;
using namespace std::chrono_literals;

namespace {

constexpr std::uint64_t kModel = 0x1122334455667788ULL;

// Answers each frame from its own thread with one grasp whose cx is the frame's width; in hold
// mode it keeps frames until release().
class FakeProcessor : public en::FrameProcessor {
 public:
  ~FakeProcessor() override { release(); }
  void submit(en::FrameJob job, std::function<void(en::FrameOutcome)> done) override {
    std::unique_lock lock(mutex_);
    ++submitted_;
    if (hold_) {
      held_.emplace_back(std::move(job), std::move(done));
      return;
    }
    lock.unlock();
    std::thread([job = std::move(job), done = std::move(done)] { done(answer(job)); }).detach();
  }
  void hold() {
    const std::lock_guard lock(mutex_);
    hold_ = true;
  }
  void release() {
    std::deque<std::pair<en::FrameJob, std::function<void(en::FrameOutcome)>>> held;
    {
      const std::lock_guard lock(mutex_);
      hold_ = false;
      held.swap(held_);
    }
    for (auto& [job, done] : held) done(answer(job));
  }
  int submitted() const {
    const std::lock_guard lock(mutex_);
    return submitted_;
  }

  static en::FrameOutcome answer(const en::FrameJob& job) {
    en::FrameOutcome out;
    if (!job.frame.data.empty() && job.frame.data[0] == 0xEE) {
      out.status = en::FrameOutcome::Status::kFailed;
      out.error = ep::ErrorCode::kBadField;
      out.detail = "undecodable";
      return out;
    }
    ep::Grasp g;
    g.cx = static_cast<float>(job.frame.width);
    // A frame starting with 0xBB gets an answer the protocol cannot encode (a detector's NaN
    // that slipped past every check before the session).
    if (!job.frame.data.empty() && job.frame.data[0] == 0xBB) g.cx = std::nanf("");
    g.score = 0.5f;
    out.grasps.grasps.push_back(g);
    out.grasps.detect_us = 7;
    return out;
  }

 private:
  mutable std::mutex mutex_;
  bool hold_ = false;
  int submitted_ = 0;
  std::deque<std::pair<en::FrameJob, std::function<void(en::FrameOutcome)>>> held_;
};

ep::Hello hello_for(const std::string& device, std::uint64_t model = kModel) {
  ep::Hello h;
  h.device_id = device;
  h.model_id = model;
  h.schemes = ep::scheme_bit(ep::Scheme::kLatent) | ep::scheme_bit(ep::Scheme::kRaw);
  h.latent_channels = 8;
  h.downsample = 16;
  return h;
}

ep::Frame raw_frame(std::uint16_t w = 4, std::uint16_t h = 2) {
  ep::Frame f;
  f.scheme = ep::Scheme::kRaw;
  f.channels = 3;
  f.height = f.image_height = h;
  f.width = f.image_width = w;
  f.scale = 1.0f / 255.0f;
  f.data.assign(std::size_t{3} * w * h, 100);
  return f;
}

class SessionTest : public ::testing::Test {
 protected:
  void start(bool tls = true) {
    const auto& pki = edgegrasp::test_support::test_pki_dir();
    en::ServerConfig cfg;
    cfg.limits = limits_;
    cfg.schemes = ep::scheme_bit(ep::Scheme::kLatent) | ep::scheme_bit(ep::Scheme::kRaw);
    cfg.allowlist = en::Allowlist({"robot-1", "intruder"});
    cfg.models.add(kModel, {8, 16});
    if (tls)
      tls_.emplace(en::make_server_tls_context(
          {pki + "/ca.crt", pki + "/server.crt", pki + "/server.key", server_keylog_}));
    server_ = std::make_unique<en::Server>(io_, cfg, tls ? &*tls_ : nullptr, processor_, metrics_);
    server_->listen({asio::ip::make_address("127.0.0.1"), 0});
    server_->start();
    for (int i = 0; i < 2; ++i) threads_.emplace_back([this] { io_.run(); });
  }
  void TearDown() override {
    processor_.release();
    if (server_) {
      auto drained = std::make_shared<std::promise<void>>();
      server_->drain([drained] { drained->set_value(); });
      drained->get_future().wait_for(5s);
    }
    work_.reset();
    io_.stop();
    for (auto& t : threads_) t.join();
  }
  el::ConnectionOptions options(const std::string& device, bool tls = true) const {
    const auto& pki = edgegrasp::test_support::test_pki_dir();
    el::ConnectionOptions o;
    o.port = server_->port();
    o.timeout = 3s;
    if (tls)
      o.tls = el::TlsFiles{pki + "/ca.crt", pki + "/devices/" + device + ".crt",
                           pki + "/devices/" + device + ".key", ""};
    return o;
  }
  static ep::Envelope expect_message(el::Connection& c) {
    auto m = c.receive();
    if (!m) throw std::runtime_error("connection closed");
    return *m;
  }
  static ep::Error expect_error_then_close(el::Connection& c) {
    const auto m = expect_message(c);
    const auto* e = std::get_if<ep::Error>(&m.message);
    if (e == nullptr)
      throw std::runtime_error("expected ERROR, got " +
                               std::string(ep::to_string(ep::type_of(m.message))));
    const auto after = c.receive();
    EXPECT_FALSE(after.has_value()) << "server kept the connection open after ERROR";
    return *e;
  }

  asio::io_context io_;
  asio::executor_work_guard<asio::io_context::executor_type> work_ = asio::make_work_guard(io_);
  std::vector<std::thread> threads_;
  en::SessionLimits limits_;
  std::string server_keylog_;  // empty: none
  std::optional<asio::ssl::context> tls_;
  FakeProcessor processor_;
  edgegrasp::server::metrics::ServerMetrics metrics_;
  std::unique_ptr<en::Server> server_;
};

}  // namespace

TEST_F(SessionTest, Hello_AcceptedWhenCertificateMatchesDeviceId) {
  start();
  el::Connection c(options("robot-1"));
  const auto ack = c.hello(hello_for("robot-1"));
  EXPECT_EQ(ack.status, ep::ErrorCode::kOk);
  EXPECT_EQ(ack.version, 1);
  EXPECT_EQ(ack.max_payload, limits_.max_payload);
  EXPECT_EQ(ack.idle_timeout_ms, limits_.idle_timeout.count());
}

TEST_F(SessionTest, Frame_AnsweredWithGraspsNamingItsSeq) {
  start();
  el::Connection c(options("robot-1"));
  ASSERT_EQ(c.hello(hello_for("robot-1")).status, ep::ErrorCode::kOk);
  const auto seq = c.send(raw_frame(33, 2));
  const auto m = expect_message(c);
  const auto* g = std::get_if<ep::Grasps>(&m.message);
  ASSERT_NE(g, nullptr);
  EXPECT_EQ(g->frame_seq, seq);
  ASSERT_EQ(g->grasps.size(), 1U);
  EXPECT_EQ(g->grasps[0].cx, 33.0f);
  EXPECT_EQ(metrics_.devices()["robot-1"].frames_in, 1U);
}

TEST_F(SessionTest, Ping_EchoedAsPong) {
  start();
  el::Connection c(options("robot-1"));
  ASSERT_EQ(c.hello(hello_for("robot-1")).status, ep::ErrorCode::kOk);
  c.send(ep::Ping{123456});
  const auto m = expect_message(c);
  const auto* p = std::get_if<ep::Pong>(&m.message);
  ASSERT_NE(p, nullptr);
  EXPECT_EQ(p->echo_us, 123456U);
}

TEST_F(SessionTest, Hello_DeviceIdOtherThanCertificateRefusedUnauthorized) {
  start();
  el::Connection c(options("intruder"));  // allowlisted, valid cert, but claims to be robot-1
  const auto ack = c.hello(hello_for("robot-1"));
  EXPECT_EQ(ack.status, ep::ErrorCode::kUnauthorized);
  EXPECT_NE(ack.reason.find("certificate"), std::string::npos) << ack.reason;
  EXPECT_FALSE(c.receive().has_value());
}

TEST_F(SessionTest, Hello_DeviceNotOnAllowlistRefused) {
  start();
  el::Connection c(options("robot-2"));  // valid certificate from the right CA, not allowlisted
  const auto ack = c.hello(hello_for("robot-2"));
  EXPECT_EQ(ack.status, ep::ErrorCode::kUnauthorized);
  EXPECT_NE(ack.reason.find("allowlist"), std::string::npos) << ack.reason;
}

TEST_F(SessionTest, Hello_UnknownModelRefusedWithReason) {
  start();
  el::Connection c(options("robot-1"));
  const auto ack = c.hello(hello_for("robot-1", 0xdeadbeefULL));
  EXPECT_EQ(ack.status, ep::ErrorCode::kUnknownModel);
  EXPECT_NE(ack.reason.find("0x00000000deadbeef"), std::string::npos) << ack.reason;
  EXPECT_NE(ack.reason.find("0x1122334455667788"), std::string::npos) << ack.reason;
}

TEST_F(SessionTest, Handshake_CertificateFromAnotherCaRefused) {
  start();
  auto o = options("robot-1");
  const auto& pki = edgegrasp::test_support::test_pki_dir();
  o.tls->cert_file = pki + "/other-ca/robot-1.crt";
  o.tls->key_file = pki + "/other-ca/robot-1.key";
  // TLS 1.3 reports the client-certificate verdict after the client's handshake has finished,
  // so the refusal shows at the first exchange at the latest.
  EXPECT_THROW(
      {
        el::Connection c(o);
        (void)c.hello(hello_for("robot-1"));
      },
      el::LinkError);
}

TEST_F(SessionTest, Handshake_NoClientCertificateRefused) {
  start();
  auto o = options("robot-1");
  const auto& pki = edgegrasp::test_support::test_pki_dir();
  o.tls->cert_file = pki + "/server.crt";  // a client context needs some key pair to load;
  o.tls->key_file = pki + "/server.key";   // the server cert is not a clientAuth cert
  EXPECT_THROW(
      {
        el::Connection c(o);
        (void)c.hello(hello_for("robot-1"));
      },
      el::LinkError);
  // The client may see the refusal before the server's strand has counted it.
  for (int i = 0; i < 200 && metrics_.connections_refused.load() == 0; ++i)
    std::this_thread::sleep_for(10ms);
  EXPECT_GE(metrics_.connections_refused.load(), 1U);
}

TEST_F(SessionTest, Malformed_BadMagicGetsErrorAndOtherSessionsKeepRunning) {
  start();
  el::Connection good(options("robot-1"));
  ASSERT_EQ(good.hello(hello_for("robot-1")).status, ep::ErrorCode::kOk);
  el::Connection bad(options("intruder"));
  ASSERT_EQ(bad.hello(hello_for("intruder")).status, ep::ErrorCode::kOk);
  std::vector<std::uint8_t> junk(24, 0x42);
  bad.send_bytes(junk);
  EXPECT_EQ(expect_error_then_close(bad).code, ep::ErrorCode::kBadMagic);
  const auto seq = good.send(raw_frame());
  const auto m = expect_message(good);
  ASSERT_TRUE(std::holds_alternative<ep::Grasps>(m.message));
  EXPECT_EQ(std::get<ep::Grasps>(m.message).frame_seq, seq);
}

TEST_F(SessionTest, OutOfOrder_SeqNotIncreasingIsUnexpectedMessage) {
  start();
  el::Connection c(options("robot-1"));
  c.send(ep::Envelope{10, hello_for("robot-1")});
  ASSERT_TRUE(std::holds_alternative<ep::HelloAck>(expect_message(c).message));
  c.send(ep::Envelope{10, raw_frame()});
  EXPECT_EQ(expect_error_then_close(c).code, ep::ErrorCode::kUnexpectedMessage);
}

TEST_F(SessionTest, OutOfOrder_FrameBeforeHelloIsUnexpectedMessage) {
  start();
  el::Connection c(options("robot-1"));
  c.send(raw_frame());
  EXPECT_EQ(expect_error_then_close(c).code, ep::ErrorCode::kUnexpectedMessage);
}

TEST_F(SessionTest, OutOfOrder_SecondHelloIsUnexpectedMessage) {
  start();
  el::Connection c(options("robot-1"));
  ASSERT_EQ(c.hello(hello_for("robot-1")).status, ep::ErrorCode::kOk);
  c.send(hello_for("robot-1"));
  EXPECT_EQ(expect_error_then_close(c).code, ep::ErrorCode::kUnexpectedMessage);
}

TEST_F(SessionTest, Frame_SchemeNotAgreedInHelloIsUnsupportedScheme) {
  start();
  el::Connection c(options("robot-1"));
  auto h = hello_for("robot-1");
  h.schemes = ep::scheme_bit(ep::Scheme::kLatent);
  ASSERT_EQ(c.hello(h).status, ep::ErrorCode::kOk);
  c.send(raw_frame());
  EXPECT_EQ(expect_error_then_close(c).code, ep::ErrorCode::kUnsupportedScheme);
}

TEST_F(SessionTest, Frame_ProcessingFailureGetsErrorWithProcessorsCode) {
  start();
  el::Connection c(options("robot-1"));
  ASSERT_EQ(c.hello(hello_for("robot-1")).status, ep::ErrorCode::kOk);
  auto f = raw_frame(1, 1);
  f.data = {0xEE, 0, 0};  // the fake refuses frames starting with 0xEE
  c.send(f);
  const auto e = expect_error_then_close(c);
  EXPECT_EQ(e.code, ep::ErrorCode::kBadField);
  EXPECT_NE(e.text.find("undecodable"), std::string::npos) << e.text;
  EXPECT_EQ(metrics_.devices()["robot-1"].frames_failed, 1U);
}

TEST_F(SessionTest, Admission_HelloOverTheSessionLimitRefusedOverloaded) {
  limits_.max_connections = 1;
  start();
  el::Connection first(options("robot-1"));
  ASSERT_EQ(first.hello(hello_for("robot-1")).status, ep::ErrorCode::kOk);
  el::Connection second(options("intruder"));
  const auto ack = second.hello(hello_for("intruder"));
  EXPECT_EQ(ack.status, ep::ErrorCode::kOverloaded);
  EXPECT_NE(ack.reason.find("limit of 1 sessions"), std::string::npos) << ack.reason;
  EXPECT_FALSE(second.receive().has_value());
  // The established robot is untouched.
  first.send(raw_frame());
  EXPECT_TRUE(std::holds_alternative<ep::Grasps>(expect_message(first).message));
}

namespace {
// Plain TCP connections that never start TLS: a slot-exhaustion attack on the pending budget.
std::vector<asio::ip::tcp::socket> silent_connections(asio::io_context& io, unsigned short port,
                                                      int n) {
  std::vector<asio::ip::tcp::socket> out;
  for (int i = 0; i < n; ++i) {
    out.emplace_back(io);
    out.back().connect({asio::ip::make_address("127.0.0.1"), port});
  }
  return out;
}
bool closed_by_peer(asio::ip::tcp::socket& s) {
  std::array<char, 1> b{};
  boost::system::error_code ec;
  s.non_blocking(true);
  (void)s.read_some(asio::buffer(b), ec);
  return ec == asio::error::eof || ec == asio::error::connection_reset;
}
}  // namespace

// Given more silent TCP connections than there are session slots, when a robot connects, then
// it is admitted: unauthenticated peers have their own budget, whose oldest member is closed to
// make room, and never count against established sessions.
TEST_F(SessionTest, Admission_SilentConnectionFloodDoesNotLockARobotOut) {
  limits_.max_connections = 4;
  limits_.max_pending = 6;
  limits_.max_pending_per_source = 6;
  limits_.handshake_timeout = 10s;  // the timeout alone would not save the robot
  start();
  asio::io_context io;
  auto flood = silent_connections(io, server_->port(), 30);
  el::Connection robot(options("robot-1"));
  ASSERT_EQ(robot.hello(hello_for("robot-1")).status, ep::ErrorCode::kOk);
  robot.send(raw_frame());
  EXPECT_TRUE(std::holds_alternative<ep::Grasps>(expect_message(robot).message));
  EXPECT_LE(server_->pending_sessions(), 6U);
  EXPECT_EQ(server_->established_sessions(), 1U);
  EXPECT_GE(metrics_.connections_evicted.load(), 24U);
  // The oldest silent connections were closed at once (their descriptors freed), not held.
  EXPECT_TRUE(closed_by_peer(flood.front()));
}

// Given one source over its pending share, then its own oldest pending connection makes room,
// and an established robot is never displaced by the flood.
TEST_F(SessionTest, Admission_EstablishedRobotKeepsServingThroughAFlood) {
  limits_.max_pending = 64;
  limits_.max_pending_per_source = 3;
  start();
  el::Connection robot(options("robot-1"));
  ASSERT_EQ(robot.hello(hello_for("robot-1")).status, ep::ErrorCode::kOk);
  asio::io_context io;
  auto flood = silent_connections(io, server_->port(), 40);
  for (int i = 0; i < 40 && server_->pending_sessions() > 3; ++i) std::this_thread::sleep_for(10ms);
  EXPECT_LE(server_->pending_sessions(), 3U);
  const auto seq = robot.send(raw_frame());
  const auto m = expect_message(robot);
  ASSERT_TRUE(std::holds_alternative<ep::Grasps>(m.message));
  EXPECT_EQ(std::get<ep::Grasps>(m.message).frame_seq, seq);
  EXPECT_EQ(server_->established_sessions(), 1U);
}

TEST_F(SessionTest, Admission_DeviceOverItsLimitReplacesItsOldestSession) {
  limits_.max_sessions_per_device = 2;
  start();
  el::Connection first(options("robot-1"));
  ASSERT_EQ(first.hello(hello_for("robot-1")).status, ep::ErrorCode::kOk);
  el::Connection second(options("robot-1"));
  ASSERT_EQ(second.hello(hello_for("robot-1")).status, ep::ErrorCode::kOk);
  el::Connection third(options("robot-1"));
  ASSERT_EQ(third.hello(hello_for("robot-1")).status, ep::ErrorCode::kOk);
  const auto e = expect_error_then_close(first);
  EXPECT_EQ(e.code, ep::ErrorCode::kOverloaded);
  EXPECT_NE(e.text.find("replaced by a newer session"), std::string::npos) << e.text;
  for (auto* c : {&second, &third}) {
    c->send(raw_frame());
    EXPECT_TRUE(std::holds_alternative<ep::Grasps>(expect_message(*c).message));
  }
  EXPECT_EQ(metrics_.connections_replaced.load(), 1U);
}

TEST_F(SessionTest, Admission_DeviceOverItsLimitRefusedUnderRefuseNew) {
  limits_.max_sessions_per_device = 1;
  limits_.device_policy = en::DevicePolicy::kRefuseNew;
  start();
  el::Connection first(options("robot-1"));
  ASSERT_EQ(first.hello(hello_for("robot-1")).status, ep::ErrorCode::kOk);
  el::Connection second(options("robot-1"));
  const auto ack = second.hello(hello_for("robot-1"));
  EXPECT_EQ(ack.status, ep::ErrorCode::kOverloaded);
  EXPECT_NE(ack.reason.find("already has 1 sessions"), std::string::npos) << ack.reason;
  first.send(raw_frame());
  EXPECT_TRUE(std::holds_alternative<ep::Grasps>(expect_message(first).message));
}

// Given a frame whose answer takes longer than the idle timeout, then the session is not idle:
// frames in flight and answers being written count as activity (a slow robot is not idle).
TEST_F(SessionTest, Limits_SlowAnswerIsNotIdle) {
  limits_.idle_timeout = 400ms;
  start();
  el::Connection c(options("robot-1"));
  ASSERT_EQ(c.hello(hello_for("robot-1")).status, ep::ErrorCode::kOk);
  processor_.hold();
  const auto seq = c.send(raw_frame());
  while (processor_.submitted() < 1) std::this_thread::sleep_for(1ms);
  std::this_thread::sleep_for(1200ms);  // three idle timeouts with the frame in flight
  processor_.release();
  const auto m = expect_message(c);
  ASSERT_TRUE(std::holds_alternative<ep::Grasps>(m.message))
      << ep::to_string(ep::type_of(m.message));
  EXPECT_EQ(std::get<ep::Grasps>(m.message).frame_seq, seq);
  // Silence after the answer still times out.
  EXPECT_EQ(expect_error_then_close(c).code, ep::ErrorCode::kTimeout);
}

// Given an answer that cannot be encoded, then only that connection closes and the server keeps
// serving others (before, encode() threw inside an Asio handler and ended the process).
TEST_F(SessionTest, Frame_UnencodableAnswerClosesOnlyThatSession) {
  start();
  el::Connection bad(options("intruder"));
  ASSERT_EQ(bad.hello(hello_for("intruder")).status, ep::ErrorCode::kOk);
  el::Connection good(options("robot-1"));
  ASSERT_EQ(good.hello(hello_for("robot-1")).status, ep::ErrorCode::kOk);
  auto f = raw_frame(1, 1);
  f.data = {0xBB, 0, 0};
  bad.send(f);
  EXPECT_FALSE(bad.receive().has_value());
  good.send(raw_frame());
  EXPECT_TRUE(std::holds_alternative<ep::Grasps>(expect_message(good).message));
}

TEST_F(SessionTest, Limits_IdleSessionTimesOut) {
  limits_.idle_timeout = 200ms;
  start();
  el::Connection c(options("robot-1"));
  ASSERT_EQ(c.hello(hello_for("robot-1")).status, ep::ErrorCode::kOk);
  EXPECT_EQ(expect_error_then_close(c).code, ep::ErrorCode::kTimeout);
}

// Given a TCP client that never starts TLS, when the handshake limit passes, then the server
// closes the connection (the slow-loris bound).
TEST_F(SessionTest, Limits_SilentTcpClientClosedAfterHandshakeTimeout) {
  limits_.handshake_timeout = 300ms;
  start();
  asio::io_context io;
  asio::ip::tcp::socket s(io);
  s.connect({asio::ip::make_address("127.0.0.1"), server_->port()});
  std::array<char, 16> buf{};
  boost::system::error_code err;
  const auto t0 = std::chrono::steady_clock::now();
  (void)s.read_some(asio::buffer(buf), err);
  EXPECT_TRUE(err == asio::error::eof || err == asio::error::connection_reset) << err.message();
  EXPECT_LT(std::chrono::steady_clock::now() - t0, 3s);
}

TEST_F(SessionTest, Limits_PayloadAboveLimitIsTooLarge) {
  limits_.max_payload = 1000;
  start();
  el::Connection c(options("robot-1"));
  ASSERT_EQ(c.hello(hello_for("robot-1")).status, ep::ErrorCode::kOk);
  c.send(raw_frame(100, 10));  // 3000 bytes of RGB
  EXPECT_EQ(expect_error_then_close(c).code, ep::ErrorCode::kTooLarge);
}

// Given a frame in flight, when the server drains, then the robot gets its GRASPS, then BYE
// (shutting_down), then EOF, and the drain callback runs once the session is gone.
TEST_F(SessionTest, Drain_FinishesInFlightFrameThenSendsBye) {
  start();
  el::Connection c(options("robot-1"));
  ASSERT_EQ(c.hello(hello_for("robot-1")).status, ep::ErrorCode::kOk);
  processor_.hold();
  const auto seq = c.send(raw_frame());
  while (processor_.submitted() < 1) std::this_thread::sleep_for(1ms);
  std::promise<void> drained;
  server_->drain([&] { drained.set_value(); });
  std::this_thread::sleep_for(50ms);
  processor_.release();
  const auto g = expect_message(c);
  ASSERT_TRUE(std::holds_alternative<ep::Grasps>(g.message));
  EXPECT_EQ(std::get<ep::Grasps>(g.message).frame_seq, seq);
  const auto b = expect_message(c);
  ASSERT_TRUE(std::holds_alternative<ep::Bye>(b.message));
  EXPECT_EQ(std::get<ep::Bye>(b.message).reason, ep::ErrorCode::kShuttingDown);
  EXPECT_FALSE(c.receive().has_value());
  EXPECT_EQ(drained.get_future().wait_for(3s), std::future_status::ready);
  server_.reset();
}

TEST_F(SessionTest, Bye_FromRobotAnsweredAfterInFlightFrames) {
  start();
  el::Connection c(options("robot-1"));
  ASSERT_EQ(c.hello(hello_for("robot-1")).status, ep::ErrorCode::kOk);
  processor_.hold();
  c.send(raw_frame());
  c.send(ep::Bye{});
  while (processor_.submitted() < 1) std::this_thread::sleep_for(1ms);
  processor_.release();
  EXPECT_TRUE(std::holds_alternative<ep::Grasps>(expect_message(c).message));
  const auto b = expect_message(c);
  ASSERT_TRUE(std::holds_alternative<ep::Bye>(b.message));
  EXPECT_EQ(std::get<ep::Bye>(b.message).reason, ep::ErrorCode::kOk);
}

TEST_F(SessionTest, Insecure_PlaintextWorksWhenServerRunsWithoutTls) {
  start(/*tls=*/false);
  el::Connection c(options("robot-1", /*tls=*/false));
  ASSERT_EQ(c.hello(hello_for("robot-1")).status, ep::ErrorCode::kOk);
  c.send(raw_frame());
  EXPECT_TRUE(std::holds_alternative<ep::Grasps>(expect_message(c).message));
}

TEST_F(SessionTest, Tls_PlaintextClientRefusedByTlsServer) {
  start();
  el::Connection c(options("robot-1", /*tls=*/false));
  EXPECT_THROW((void)c.hello(hello_for("robot-1")), el::LinkError);
}

namespace {
std::string read_text(const std::string& path) {
  std::ifstream in(path);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}
}  // namespace

// Given --tls-keylog on both ends, a session's secrets land in both files in the NSS key log
// format Wireshark reads, under the same client random; without it nothing is written.
TEST_F(SessionTest, Tls_KeylogWritesTheSessionSecretsOnlyWhenAsked) {
  const std::string dir = ::testing::TempDir();
  server_keylog_ = dir + "edgegrasp_server_keylog.txt";
  const std::string robot_keylog = dir + "edgegrasp_robot_keylog.txt";
  std::remove(server_keylog_.c_str());
  std::remove(robot_keylog.c_str());
  start();
  auto o = options("robot-1");
  o.tls->keylog_file = robot_keylog;
  {
    el::Connection c(o);
    ASSERT_EQ(c.hello(hello_for("robot-1")).status, ep::ErrorCode::kOk);
  }
  el::Connection plain(options("robot-1"));  // no key log on this one
  ASSERT_EQ(plain.hello(hello_for("robot-1")).status, ep::ErrorCode::kOk);
  const auto robot = read_text(robot_keylog);
  const auto server = read_text(server_keylog_);
  const auto first = robot.find("CLIENT_TRAFFIC_SECRET_0 ");
  ASSERT_NE(first, std::string::npos) << robot;
  const auto line = robot.substr(first, robot.find('\n', first) - first);
  EXPECT_NE(server.find(line), std::string::npos) << "server log lacks the robot's line " << line;
  // The robot wrote its one session only; the server both.
  EXPECT_EQ(robot.find("CLIENT_TRAFFIC_SECRET_0 ", first + 1), std::string::npos);
  EXPECT_NE(server.find("CLIENT_TRAFFIC_SECRET_0 ", server.find(line) + line.size()),
            std::string::npos);
}
