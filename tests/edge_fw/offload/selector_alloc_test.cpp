// Nothing allocates per frame after Selector::create(): counted by a replaced global operator new
// over 1000 frames of every call the app makes, JSON formatting into a caller buffer included.
#include <gtest/gtest.h>

#include <array>
#include <atomic>
#include <cstdlib>
#include <memory>
#include <new>
#include <vector>

#include "edgegrasp/edge_fw/offload/decision_json.hpp"
#include "edgegrasp/edge_fw/offload/selector.hpp"
#include "link_sim.hpp"

namespace {
std::atomic<std::size_t> g_allocations{0};
}

// Not inlined: GCC would otherwise pair malloc/free with new/delete at the call sites and warn
// -Wmismatched-new-delete in optimized builds.
[[gnu::noinline]] void* operator new(std::size_t n) {
  ++g_allocations;
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
[[gnu::noinline]] void operator delete(void* p) noexcept {
  std::free(p);
}
[[gnu::noinline]] void operator delete(void* p, std::size_t) noexcept {
  std::free(p);
}

namespace edgegrasp::edge_fw::offload {
namespace {

TEST(SelectorAllocations, Counter_SeesAllocations) {
  const std::size_t before = g_allocations.load();
  auto v = std::make_unique<std::vector<int>>(100);
  EXPECT_GE(g_allocations.load() - before, 2u);
}

// Given a selector over the seven offload options, when 1000 frames run every per-frame call
// (decide, write complete, write pending, TCP_INFO, PONG, result, JSON into a stack buffer), then
// operator new is never called.
TEST(SelectorAllocations, FramesAfterCreate_AllocateNothing) {
  const auto options = test::offload_options();
  const auto specs = test::specs(options);
  auto selector = Selector::create({}, specs, test::kOriginalAccuracy);
  ASSERT_TRUE(selector);
  std::array<char, kDecisionJsonMaxBytes> json{};
  std::size_t json_bytes = 0;

  const std::size_t before = g_allocations.load();
  for (int i = 0; i < 1000; ++i) {
    const double t = i / 30.0;
    const Decision d = selector->decide(test::at(t));
    const test::SimOption& o = options[d.option];
    WriteSample w;
    w.bytes = static_cast<std::size_t>(o.bytes);
    w.elapsed = test::dur(o.bytes / (i < 500 ? 2e6 : 1e5));
    selector->on_write_pending(test::at(t + 0.001), d.option, w.bytes, w.elapsed / 2);
    selector->on_write_complete(test::at(t + 0.002), d.option, w);
    TcpInfoSample info;
    info.delivery_rate_bytes_per_s = 1.5e6;
    info.app_limited = (i % 2) == 0;
    info.rtt = std::chrono::milliseconds(12);
    selector->on_tcp_info(test::at(t + 0.002), info);
    if (i % 15 == 0) selector->on_rtt(test::at(t + 0.003), std::chrono::milliseconds(10));
    FrameResult r;
    r.bytes_sent = w.bytes;
    r.edge_compute = test::dur(o.edge_s);
    r.server_compute = test::dur(o.server_s);
    r.latency = test::dur(o.edge_s + o.server_s + 0.01) + w.elapsed;
    selector->on_frame_result(test::at(t + 0.03), d, r);
    json_bytes += write_decision_json(d, json);
  }
  const std::size_t allocations = g_allocations.load() - before;
  EXPECT_EQ(allocations, 0u);
  EXPECT_GT(json_bytes, 1000u);
}

}  // namespace
}  // namespace edgegrasp::edge_fw::offload
