// The graph runner allocates nothing per frame after create(): counted by a replaced global
// operator new. Also prints the memory the encoder holds (arena + packed weights).
#include <gtest/gtest.h>

#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <new>

#include "edgegrasp/edge_fw/codec/latent_coder.hpp"
#include "edgegrasp/edge_fw/codec/latent_frame.hpp"
#include "edgegrasp/edge_fw/result.hpp"
#include "edgegrasp/int8/model/graph_runner.hpp"
#include "edgegrasp/int8/model/model_loader.hpp"
#include "edgegrasp/protocol/encoder.hpp"
#include "edgegrasp/test_support/golden_files.hpp"

namespace {
std::atomic<std::size_t> g_allocations{0};
}

// Every form of operator new funnels through these (the sized/array/nothrow forms default to
// them; the aligned forms are replaced too, since the arena uses them).
void* operator new(std::size_t n) {
  ++g_allocations;
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
void* operator new(std::size_t n, std::align_val_t a) {
  ++g_allocations;
  const auto al = static_cast<std::size_t>(a);
  if (void* p = std::aligned_alloc(al, (n + al - 1) / al * al)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n, std::align_val_t a) {
  return operator new(n, a);
}
void operator delete(void* p) noexcept {
  std::free(p);
}
void operator delete(void* p, std::size_t) noexcept {
  std::free(p);
}
void operator delete(void* p, std::align_val_t) noexcept {
  std::free(p);
}
void operator delete(void* p, std::size_t, std::align_val_t) noexcept {
  std::free(p);
}
void operator delete[](void* p, std::align_val_t) noexcept {
  std::free(p);
}
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept {
  std::free(p);
}

namespace edgegrasp::edge_fw {
namespace {

// The counter itself: a vector allocation is seen (else a zero below would prove nothing).
TEST(EncoderAllocations, Counter_SeesAllocations) {
  const std::size_t before = g_allocations.load();
  auto v = std::make_unique<std::vector<int>>(100);
  EXPECT_GE(g_allocations.load() - before, 2u);
}

// Given an encoder created for 240×320 and one warm-up frame, when three more frames are encoded
// and entropy-coded into a caller buffer, then operator new is never called.
TEST(EncoderAllocations, FramesAfterWarmUp_AllocateNothing) {
  const auto bytes = test_support::read_file(test_support::golden_dir() + "random_model.egm");
  Result<int8::model::ModelFile> r = int8::model::load_model(bytes);
  ASSERT_TRUE(r) << r.error().describe();
  const auto rgb = test_support::read_file(test_support::golden_dir() + "qvga_240x320.rgb");
  auto enc = int8::model::GraphRunner::create(*r, 240, 320, int8::kernels::best_isa());
  ASSERT_TRUE(enc) << enc.error().describe();
  std::vector<std::uint8_t> stream(codec::max_bitstream_bytes(enc->latent_shape().elements()));
  ASSERT_EQ(codec::encode_latent(*enc->run(rgb), r->tables, stream).error,
            entropy::Error::kOk);  // warm-up

  const std::size_t before = g_allocations.load();
  std::size_t bytes_out = 0;
  for (int frame = 0; frame < 3; ++frame) {
    const auto latent = enc->run(rgb);
    ASSERT_TRUE(latent);
    const auto res = codec::encode_latent(*latent, r->tables, stream);
    ASSERT_EQ(res.error, entropy::Error::kOk);
    bytes_out = res.bytes;
  }
  EXPECT_EQ(g_allocations.load() - before, 0u);
  EXPECT_EQ(bytes_out, 25540u);  // the golden stream's length (the golden test checks its bytes)
  std::printf(
      "encoder memory at 240x320 (%s): arena %zu B (scratch %zu B), packed weights %zu B, "
      "%.1f MMAC/frame\n",
      std::string(int8::kernels::isa_name(enc->isa())).c_str(), enc->arena_bytes(),
      enc->scratch_bytes(), enc->packed_weight_bytes(), static_cast<double>(enc->macs()) / 1e6);
  // Sanity of the plan: far below the sum of all tensors (13 tensors, up to 80·60·96 bytes each).
  EXPECT_LT(enc->arena_bytes(), 2u * 1024u * 1024u);
}

// The whole send path of a frame up to the socket: given one warm-up frame, when three more are
// encoded, entropy-coded into a caller buffer, viewed as a LATENT FRAME and encoded onto the wire
// into a caller-owned buffer, then operator new is never called, and the wire bytes equal what
// the owning encoder gives for the same frame.
TEST(EncoderAllocations, SendPathAfterWarmUp_AllocatesNothing) {
  const auto bytes = test_support::read_file(test_support::golden_dir() + "random_model.egm");
  Result<int8::model::ModelFile> r = int8::model::load_model(bytes);
  ASSERT_TRUE(r) << r.error().describe();
  const auto rgb = test_support::read_file(test_support::golden_dir() + "qvga_240x320.rgb");
  auto enc = int8::model::GraphRunner::create(*r, 240, 320, int8::kernels::best_isa());
  ASSERT_TRUE(enc) << enc.error().describe();
  std::vector<std::uint8_t> stream(codec::max_bitstream_bytes(enc->latent_shape().elements()));
  std::vector<std::uint8_t> wire;
  const auto send = [&](std::uint32_t seq) {
    const auto latent = enc->run(rgb);
    if (!latent) return false;
    const auto coded = codec::encode_latent(*latent, r->tables, stream);
    if (coded.error != entropy::Error::kOk) return false;
    const auto frame = codec::latent_frame_view(*r, enc->latent_shape(), 240, 320,
                                                std::span(stream).first(coded.bytes), seq);
    wire.clear();
    (void)protocol::encode(protocol::EnvelopeView{seq, frame}, wire);
    return true;
  };
  ASSERT_TRUE(send(1));  // warm-up: the wire buffer grows once

  const std::size_t before = g_allocations.load();
  bool ok = true;
  for (std::uint32_t seq = 2; seq < 5; ++seq) ok = ok && send(seq);
  EXPECT_EQ(g_allocations.load() - before, 0u);
  ASSERT_TRUE(ok);
  const auto owning = protocol::encode(protocol::Envelope{
      4, codec::latent_frame(*r, enc->latent_shape(), 240, 320,
                             std::span(stream).first(wire.size() - 24 - 32), 4)});
  EXPECT_EQ(wire, owning);
}

// The same with 3 worker threads, every op split: the pool is made at create(); a frame wakes
// it and waits on barriers, which allocate nothing; nor does the measured fallback, whose first
// frames alternate the workers and the calling thread.
TEST(EncoderAllocations, ThreadedFramesAfterWarmUp_AllocateNothing) {
  const auto bytes = test_support::read_file(test_support::golden_dir() + "random_model.egm");
  Result<int8::model::ModelFile> r = int8::model::load_model(bytes);
  ASSERT_TRUE(r) << r.error().describe();
  const auto rgb = test_support::read_file(test_support::golden_dir() + "qvga_240x320.rgb");
  auto enc = int8::model::GraphRunner::create(*r, 240, 320, int8::kernels::best_isa(),
                                              {.threads = 3, .min_split_work = 0});
  ASSERT_TRUE(enc) << enc.error().describe();
  ASSERT_EQ(enc->threads(), 3u);
  ASSERT_EQ(enc->split_ops(), r->ops.size());
  ASSERT_TRUE(enc->run(rgb));  // warm-up
  const std::size_t before = g_allocations.load();
  int on_workers = 0;
  for (int frame = 0; frame < 4; ++frame) {
    ASSERT_TRUE(enc->run(rgb));
    on_workers += enc->ran_on_workers() ? 1 : 0;
  }
  EXPECT_EQ(g_allocations.load() - before, 0u);
  EXPECT_EQ(on_workers, 2);
}

}  // namespace
}  // namespace edgegrasp::edge_fw
