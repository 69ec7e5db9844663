// RobotLink against TinyServer (tiny_server.hpp), a small protocol server on plain POSIX sockets,
// so each test controls exactly what the server does: answer, hold answers back, go silent,
// close, come back.
#include <gtest/gtest.h>

#include <chrono>
#include <optional>
#include <thread>
#include <vector>

#include "edgegrasp/link/backoff.hpp"
#include "edgegrasp/link/robot_link.hpp"
#include "tiny_server.hpp"

namespace el = edgegrasp::link;
namespace ep = edgegrasp::protocol;
using namespace std::chrono_literals;

namespace {

using edgegrasp::link::test::TinyServer;
using edgegrasp::link::test::wait_for;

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
