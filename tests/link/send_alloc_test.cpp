// RobotLink::send allocates nothing once the link runs, counted by a replaced global operator new
// (its own executable). Counted: the allocations of the thread that calls send(), during the
// send() calls only. The link's I/O thread allocates when it parses an answer (its grasps) and
// reports a drop (its text): those are counted apart and printed, not asserted.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <new>
#include <optional>
#include <set>
#include <thread>
#include <vector>

#include "edgegrasp/link/robot_link.hpp"
#include "tiny_server.hpp"

namespace {
std::atomic<std::size_t> g_all{0};      // every thread
std::atomic<std::size_t> g_counted{0};  // threads with t_counting set
thread_local bool t_counting = false;

void count() {
  ++g_all;
  if (t_counting) ++g_counted;
}
}  // namespace

// Every form of operator new funnels through these (the sized/array/nothrow forms default to
// them; the aligned forms are replaced too). None of them is inlined: GCC 12 at -O3 would
// otherwise see a malloc()'ed pointer reach the sized operator delete in the callers it inlines
// them into and warn (-Wmismatched-new-delete), as the armhf build did.
[[gnu::noinline]] void* operator new(std::size_t n) {
  count();
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
[[gnu::noinline]] void* operator new(std::size_t n, std::align_val_t a) {
  count();
  const auto al = static_cast<std::size_t>(a);
  if (void* p = std::aligned_alloc(al, (n + al - 1) / al * al)) return p;
  throw std::bad_alloc();
}
[[gnu::noinline]] void* operator new[](std::size_t n, std::align_val_t a) {
  return operator new(n, a);
}
[[gnu::noinline]] void operator delete(void* p) noexcept {
  std::free(p);
}
[[gnu::noinline]] void operator delete(void* p, std::size_t) noexcept {
  std::free(p);
}
[[gnu::noinline]] void operator delete(void* p, std::align_val_t) noexcept {
  std::free(p);
}
[[gnu::noinline]] void operator delete(void* p, std::size_t, std::align_val_t) noexcept {
  std::free(p);
}
[[gnu::noinline]] void operator delete[](void* p, std::align_val_t) noexcept {
  std::free(p);
}
[[gnu::noinline]] void operator delete[](void* p, std::size_t, std::align_val_t) noexcept {
  std::free(p);
}

namespace el = edgegrasp::link;
namespace ep = edgegrasp::protocol;
using namespace std::chrono_literals;
using edgegrasp::link::test::TinyServer;
using edgegrasp::link::test::wait_for;

namespace {

el::LinkOptions options(std::uint16_t port) {
  el::LinkOptions o;
  o.port = port;
  o.hello.device_id = "robot-1";
  o.hello.schemes = ep::scheme_bit(ep::Scheme::kRaw);
  o.ping_period = 50ms;
  o.backoff = {20ms, 200ms, 2.0};
  o.jitter_seed = 1;
  return o;
}

// A RAW frame of h x w pixels viewing `bytes` (the caller's buffer, as the edge's encoder fills).
ep::FrameView raw_view(const std::vector<std::uint8_t>& bytes, std::uint16_t h, std::uint16_t w) {
  ep::FrameView f;
  f.scheme = ep::Scheme::kRaw;
  f.channels = 3;
  f.height = f.image_height = h;
  f.width = f.image_width = w;
  f.scale = 1.0f / 255.0f;
  f.data = bytes;
  return f;
}

// send() with this thread's allocations counted.
std::optional<el::FrameId> counted_send(el::RobotLink& link, const ep::FrameView& f) {
  t_counting = true;
  const auto id = link.send(f);
  t_counting = false;
  return id;
}

// Waits until every frame in `ids` was answered or dropped, each exactly once; false on timeout.
bool settle(el::RobotLink& link, std::set<el::FrameId> ids, std::size_t& answered,
            std::set<el::FrameId>* answered_ids = nullptr) {
  const auto until = std::chrono::steady_clock::now() + 5s;
  while (!ids.empty() && std::chrono::steady_clock::now() < until) {
    const auto e = link.next_event(50ms);
    if (!e) continue;
    if (e->kind == el::LinkEvent::Kind::kGrasps || e->kind == el::LinkEvent::Kind::kDropped) {
      if (ids.erase(e->frame) != 1) return false;  // unknown, or reported twice
      if (e->kind != el::LinkEvent::Kind::kGrasps) continue;
      ++answered;
      if (answered_ids != nullptr) answered_ids->insert(e->frame);
    }
  }
  return ids.empty();
}

}  // namespace

// The counter itself: this thread's allocation is seen, another thread's is not.
TEST(SendAllocations, Counter_SeesOnlyTheCountingThread) {
  std::atomic<bool> go{false}, done{false};
  std::thread other([&] {
    while (!go) std::this_thread::yield();
    auto v = std::make_unique<std::vector<int>>(100);
    done = true;
  });
  t_counting = true;
  const std::size_t before = g_counted.load(), before_all = g_all.load();
  go = true;
  while (!done) std::this_thread::yield();
  const std::size_t others = g_counted.load() - before;
  auto mine = std::make_unique<std::vector<int>>(100);
  t_counting = false;
  other.join();
  EXPECT_EQ(others, 0u);
  EXPECT_GE(g_counted.load() - before, 2u);
  EXPECT_GE(g_all.load() - before_all, 4u);
}

// Given a plaintext link to a loopback server that answers every frame, and 8 warm-up frames,
// when 200 frames of 19.2 KB (below the slot capacity) are sent one at a time, each answered
// before the next, then the sending thread allocates nothing in send(), and every frame is
// answered.
TEST(SendAllocations, FramesAfterWarmUp_AllocateNothingOnTheSendingThread) {
  TinyServer server;
  el::RobotLink link(options(server.port()));
  ASSERT_TRUE(wait_for(link, el::LinkEvent::Kind::kConnected));
  std::vector<std::uint8_t> bytes(3 * 64 * 100, 7);
  const auto frame = raw_view(bytes, 64, 100);
  std::size_t answered = 0;
  for (int i = 0; i < 8; ++i) {
    const auto id = link.send(frame);
    ASSERT_TRUE(id);
    ASSERT_TRUE(settle(link, {*id}, answered));
  }

  const std::size_t before = g_counted.load(), before_all = g_all.load();
  answered = 0;
  constexpr int kFrames = 200;
  for (int i = 0; i < kFrames; ++i) {
    bytes[static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(i);  // new content each frame
    const auto id = counted_send(link, frame);
    ASSERT_TRUE(id);
    ASSERT_TRUE(settle(link, {*id}, answered));
  }
  EXPECT_EQ(g_counted.load() - before, 0u);
  EXPECT_EQ(answered, static_cast<std::size_t>(kFrames));
  EXPECT_GE(server.frames(), 8 + kFrames);
  std::printf(
      "%d frames: %zu allocations in send(); %zu in all threads (the server's, the link's reads)\n",
      kFrames, g_counted.load() - before, g_all.load() - before_all);
}

// Given the same link, when bursts of 16 frames are sent back to back (faster than the uplink
// takes them, so older ones are superseded while waiting: latest wins), then send() still
// allocates nothing, and every frame is reported exactly once, answered or dropped, with the
// last of each burst answered.
TEST(SendAllocations, BackToBackBursts_AllocateNothingAndAccountEveryFrame) {
  TinyServer server;
  el::RobotLink link(options(server.port()));
  ASSERT_TRUE(wait_for(link, el::LinkEvent::Kind::kConnected));
  std::vector<std::uint8_t> bytes(3 * 64 * 100, 9);
  const auto frame = raw_view(bytes, 64, 100);
  std::size_t answered = 0;
  for (int burst = 0; burst < 2; ++burst) {  // warm-up: every slot used once
    std::set<el::FrameId> ids;
    for (int i = 0; i < 16; ++i) ids.insert(*link.send(frame));
    ASSERT_TRUE(settle(link, ids, answered));
  }

  const std::size_t before = g_counted.load();
  std::size_t frames = 0;
  answered = 0;
  for (int burst = 0; burst < 10; ++burst) {
    std::set<el::FrameId> ids;
    el::FrameId last = 0;
    for (int i = 0; i < 16; ++i) {
      const auto id = counted_send(link, frame);
      ASSERT_TRUE(id);
      ids.insert(*id);
      last = *id;
    }
    frames += ids.size();
    std::set<el::FrameId> answered_ids;
    ASSERT_TRUE(settle(link, ids, answered, &answered_ids));
    EXPECT_EQ(answered_ids.count(last), 1u) << "burst " << burst;  // the newest is never dropped
  }
  EXPECT_EQ(g_counted.load() - before, 0u);
  EXPECT_EQ(frames, 160u);
  std::printf("bursts: %zu frames, %zu answered, the rest superseded\n", frames, answered);
}

// A frame bigger than the slot capacity grows its slot once: given 1 KiB slots and warm-up with
// 4 KiB frames, the next 4 KiB frames allocate nothing in send().
TEST(SendAllocations, FrameAboveSlotCapacity_GrowsItsSlotOnce) {
  TinyServer server;
  auto o = options(server.port());
  o.frame_slot_bytes = 1024;
  el::RobotLink link(o);
  ASSERT_TRUE(wait_for(link, el::LinkEvent::Kind::kConnected));
  std::vector<std::uint8_t> bytes(3 * 32 * 43, 5);  // 4128 B
  const auto frame = raw_view(bytes, 32, 43);
  std::size_t answered = 0;
  const std::size_t first = g_counted.load();
  const auto id = counted_send(link, frame);
  ASSERT_TRUE(id);
  EXPECT_GE(g_counted.load() - first, 1u);  // the slot grew
  ASSERT_TRUE(settle(link, {*id}, answered));
  for (int i = 0; i < 4; ++i) ASSERT_TRUE(settle(link, {*link.send(frame)}, answered));

  const std::size_t before = g_counted.load();
  for (int i = 0; i < 50; ++i) {
    const auto next = counted_send(link, frame);
    ASSERT_TRUE(next);
    ASSERT_TRUE(settle(link, {*next}, answered));
  }
  EXPECT_EQ(g_counted.load() - before, 0u);
  EXPECT_EQ(answered, 55u);
}
