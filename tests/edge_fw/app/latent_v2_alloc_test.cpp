// Codec v2 allocates nothing per frame after the first, counted by a replaced global operator new
// (its own executable): the edge's LATENT v2 FrameEncoder (image → FRAME, the caller's Frame
// reused), codec::LatentEncoderV2 alone on one and on three threads, and the server's
// int8::codec::LatentDecoderV2 (data → y).
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <memory>
#include <new>
#include <vector>

#include "edgegrasp/edge_fw/app/frame_encoder.hpp"
#include "edgegrasp/edge_fw/codec/latent_encoder_v2.hpp"
#include "edgegrasp/int8/codec/latent_stream_v2.hpp"
#include "edgegrasp/test_support/codec_v2_files.hpp"

namespace {
std::atomic<std::size_t> g_allocations{0};
}

// Every form of operator new funnels through these (the sized/array/nothrow forms default to
// them; the aligned forms are replaced too, since the arena uses them). None is inlined (GCC 12
// -O3 -Wmismatched-new-delete on armhf otherwise).
[[gnu::noinline]] void* operator new(std::size_t n) {
  ++g_allocations;
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
[[gnu::noinline]] void* operator new(std::size_t n, std::align_val_t a) {
  ++g_allocations;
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

namespace edgegrasp::edge_fw {
namespace {

using Bytes = std::vector<std::uint8_t>;

class LatentV2Allocations : public ::testing::Test {
 protected:
  int8::codec::CodecBundle bundle = [] {
    auto b = int8::codec::parse_codec_bundle(test_support::golden_bundle_bytes());
    if (!b) throw std::runtime_error("bundle.egc refused: " + b.error().describe());
    return std::move(b).value();
  }();
  Bytes rgb = test_support::read_file(test_support::golden_dir() +
                                      "qvga_240x320.rgb");  // the robot's 320×240
};

// The counter itself: a vector allocation is seen (else a zero below would prove nothing).
TEST_F(LatentV2Allocations, Counter_SeesAllocations) {
  const std::size_t before = g_allocations.load();
  auto v = std::make_unique<std::vector<int>>(100);
  EXPECT_GE(g_allocations.load() - before, 2u);
}

// Given the v2 FrameEncoder and one warm-up frame (the caller's Frame::data grows once), when
// three more frames are encoded into the same Frame, then operator new is never called and every
// frame is the same FRAME.
TEST_F(LatentV2Allocations, FrameEncoderAfterWarmUp_AllocatesNothing) {
  auto made = app::make_latent_encoder_v2(bundle, "latent-v2", 240, 320, 1);
  ASSERT_TRUE(made) << made.error().describe();
  protocol::Frame frame;
  ASSERT_TRUE(made.value()->encode(rgb, 1, frame));
  const protocol::Frame first = frame;
  const std::size_t before = g_allocations.load();
  bool ok = true;
  for (std::uint64_t t = 2; t < 5; ++t) ok = made.value()->encode(rgb, t, frame).ok() && ok;
  EXPECT_EQ(g_allocations.load() - before, 0u);
  ASSERT_TRUE(ok);
  EXPECT_EQ(frame.data, first.data);
  EXPECT_EQ(frame.capture_us, 4u);
}

// codec::LatentEncoderV2 on one and on three threads (every op split), after one warm-up frame.
TEST_F(LatentV2Allocations, EncoderAfterWarmUp_AllocatesNothingOnOneOrThreeThreads) {
  for (const std::uint32_t threads : {1u, 3u}) {
    SCOPED_TRACE(std::to_string(threads) + " thread(s)");
    auto enc = codec::LatentEncoderV2::create(bundle, 240, 320, int8::kernels::best_isa(),
                                              {.threads = threads, .min_split_work = 0});
    ASSERT_TRUE(enc) << enc.error().describe();
    ASSERT_TRUE(enc->encode(rgb));
    const std::size_t before = g_allocations.load();
    bool ok = true;
    for (int frame = 0; frame < 3; ++frame) ok = enc->encode(rgb).ok() && ok;
    EXPECT_EQ(g_allocations.load() - before, 0u);
    EXPECT_TRUE(ok);
  }
}

// The server's side: int8::codec::LatentDecoderV2 decodes the same data three times, allocating
// nothing after create().
TEST_F(LatentV2Allocations, DecoderAfterCreate_AllocatesNothing) {
  auto enc = codec::LatentEncoderV2::create(bundle, 240, 320);
  ASSERT_TRUE(enc) << enc.error().describe();
  const auto data = enc->encode(rgb);
  ASSERT_TRUE(data) << data.error().describe();
  const Bytes sent(data->begin(), data->end());
  auto dec = int8::codec::LatentDecoderV2::create(bundle, 30, 40);
  ASSERT_TRUE(dec) << dec.error().describe();
  const std::size_t before = g_allocations.load();
  bool ok = true;
  for (int frame = 0; frame < 3; ++frame) ok = dec->decode(sent).ok() && ok;
  EXPECT_EQ(g_allocations.load() - before, 0u);
  EXPECT_TRUE(ok);
}

}  // namespace
}  // namespace edgegrasp::edge_fw
