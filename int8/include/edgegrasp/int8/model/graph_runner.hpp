#pragma once
// The graph runner: runs any loaded model's ops (CONV2D, ADD, DEPTH_TO_SPACE) over one arena
// planned when the runner is created. After create(), run() allocates nothing: every tensor, the
// preprocessed input and the kernels' scratch live in the arena; packed weights live in a second
// buffer made at create(). The edge's image encoder is one use of it (encoder.hpp).

#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "edgegrasp/int8/kernels/conv2d.hpp"
#include "edgegrasp/int8/model/measured_fallback.hpp"
#include "edgegrasp/int8/model/model_file.hpp"
#include "edgegrasp/int8/result.hpp"

namespace edgegrasp::int8::model {

class WorkerPool;

struct TensorShape {
  std::int32_t h = 0, w = 0, c = 0;
  std::size_t elements() const noexcept {
    return static_cast<std::size_t>(h) * static_cast<std::size_t>(w) * static_cast<std::size_t>(c);
  }
};

// kReuse shares arena memory between tensors whose lifetimes do not overlap; kKeepAll gives
// every tensor its own block (so tensor() shows all of them after a run).
enum class ArenaPlan : std::uint8_t { kReuse, kKeepAll };

// An op's work in multiply-accumulate equivalents: a CONV's MACs; an ADD counts kAddElementWork
// per element (bench_edge_encoder's per-layer table, AVX-512 VNNI: an ADD of 76 800 elements
// 0.059 ms, a 3×3 conv of 44.2 M MACs 0.110 ms, so one element ≈ 300 MACs).
inline constexpr std::uint64_t kAddElementWork = 256;
// Below this much work per worker an op runs on the calling thread alone: splitting it would
// cost more in barriers (≈ 1 µs spinning, 5–50 µs if a worker has to be woken) than it saves
// (2^20 MACs ≈ 2.6 µs at 400 GMAC/s on VNNI, ≈ 100 µs on a Cortex-A53).
inline constexpr std::uint64_t kDefaultMinSplitWork = 1u << 20;

struct RunnerOptions {
  ArenaPlan plan = ArenaPlan::kReuse;
  // Workers (1..GraphRunner::kMaxThreads) that share each op; the caller is worker 0.
  std::uint32_t threads = 1;
  // An op is split across the workers only if each gets at least this much work (0: split every
  // op, as the tests do to cover idle workers). No op split: the pool is never woken.
  std::uint64_t min_split_work = kDefaultMinSplitWork;
  // Time frames run on the workers and on the calling thread alone and run the faster, so more
  // threads never run slower than one (a loaded or oversubscribed machine, where the workers
  // wait for each other's time slices); the decision is MeasuredFallback's
  // (measured_fallback.hpp). false: every frame runs on the workers (the tests).
  bool measured_fallback = true;
  // With ArenaPlan::kReuse: run a CONV2D whose output only the next op, an ADD, reads (and that
  // is not the latent) as one step with that ADD (kernels::conv2d_add): the conv's tensor is then
  // never written. Bit-identical either way. kKeepAll never fuses (every tensor must show).
  bool fuse_conv_add = true;
};

// Every tensor's shape (by tensor index) for height×width RGB frames, without packing weights or
// laying out an arena: what a robot-side client needs to describe its latent without running the
// encoder (the load generator). Refuses as GraphRunner::create does: kInvalidArgument (where =
// "arguments") for a size outside 1..8192, kUnsupportedShape (where = "op i") for a size at which
// some op's output is empty, its parameters are not valid for the kernels, or an ADD's inputs
// disagree. create() plans with it, so both always agree.
Result<std::vector<TensorShape>> plan_tensor_shapes(const ModelFile& model, std::int32_t height,
                                                    std::int32_t width);
// plan_tensor_shapes' shape of the latent (the last op's output).
Result<TensorShape> plan_latent_shape(const ModelFile& model, std::int32_t height,
                                      std::int32_t width);

class GraphRunner {
 public:
  static constexpr std::uint32_t kMaxThreads = 64;

  // Plans every tensor's shape for height×width RGB frames, packs the weights for `isa` and lays
  // out the arena. Refuses (kInvalidArgument) a size outside 1..8192 or threads outside
  // 1..kMaxThreads (where = "arguments"), and (kUnsupportedShape, where = "op i") a size for which
  // some op's output is empty or an ADD's inputs disagree. With threads > 1 the pool (threads − 1
  // threads) is made here, once. A split op's rows (the preprocessed input's, a conv's output
  // rows) or an ADD's elements go to the workers in one contiguous range each, with one barrier
  // after each split op. Each worker pads the input rows its output rows read into its own view
  // of the one conv scratch, shifted by the rows neighbours share (k_h − stride_h; the arena grows
  // by that much per extra worker), so a conv needs no barrier between padding and computing.
  // Every thread count and split gives bit-identical output.
  // The CONV2D + ADD pairs are fused here too (RunnerOptions::fuse_conv_add), before the arena.
  static Result<GraphRunner> create(const ModelFile& model, std::int32_t height, std::int32_t width,
                                    kernels::Isa isa, const RunnerOptions& options = {});

  // One frame: rgb is height×width×3 uint8. Returns the last op's output (for an encoder model,
  // the latent: NHWC int8, latent_shape()), a view into the arena valid until the next call.
  // Refuses (kInvalidArgument) an rgb of the wrong size without touching the arena. Allocates
  // only to describe a refusal.
  // Refuses (kInvalidArgument) a model whose input is an int8 tensor (use run_tensor()).
  Result<std::span<const std::int8_t>> run(std::span<const std::uint8_t> rgb);
  // The same for a model whose input is an int8 tensor (format version 2, input_kind 1: codec
  // v2's hyper networks): `input` is height×width×in_channels int8, NHWC, copied into the arena
  // as is. Refuses (kInvalidArgument) an RGB model or an input of the wrong size.
  Result<std::span<const std::int8_t>> run_tensor(std::span<const std::int8_t> input);

  // The tensor `t` of the last run() (for op-by-op comparisons), NHWC. With ArenaPlan::kReuse
  // only the latent is sure to survive the frame.
  std::span<const std::int8_t> tensor(std::uint32_t t) const noexcept;
  TensorShape tensor_shape(std::uint32_t t) const noexcept { return tensors_[t].shape; }
  TensorShape latent_shape() const noexcept { return tensors_[latent_].shape; }
  std::int32_t input_height() const noexcept { return height_; }
  std::int32_t input_width() const noexcept { return width_; }

  kernels::Isa isa() const noexcept { return isa_; }
  std::uint32_t threads() const noexcept { return threads_; }
  // How many ops are split across the workers (0 with one thread, or when no op is big enough);
  // a fused CONV2D + ADD counts as its two ops.
  std::uint32_t split_ops() const noexcept;
  // How many CONV2D + ADD pairs run fused (RunnerOptions::fuse_conv_add).
  std::uint32_t fused_ops() const noexcept;
  // Whether the last run() used the workers (false: one thread, or the measured fallback).
  bool ran_on_workers() const noexcept { return ran_on_workers_; }
  std::size_t arena_bytes() const noexcept { return arena_size_; }
  std::size_t packed_weight_bytes() const noexcept { return packed_size_; }
  std::size_t scratch_bytes() const noexcept { return scratch_size_; }
  std::uint64_t macs() const noexcept { return macs_; }  // multiply-accumulates per frame

 private:
  struct AlignedFree {
    void operator()(std::byte* p) const noexcept;
  };
  struct PoolDelete {  // WorkerPool stays out of this header (it pulls in <thread>)
    void operator()(WorkerPool* p) const noexcept;
  };
  using Buffer = std::unique_ptr<std::byte[], AlignedFree>;
  static Buffer allocate(std::size_t bytes);

  struct Tensor {
    TensorShape shape;
    std::size_t offset = 0;  // in the arena
  };
  struct ConvStep {
    kernels::Conv2dParams params;
    std::uint32_t in, out;
    std::size_t packed_offset, packed_size;
  };
  struct AddStep {
    kernels::AddParams params;
    std::uint32_t in1, in2, out;
  };
  struct DepthToSpaceStep {
    kernels::DepthToSpaceParams params;
    std::uint32_t in, out;
  };
  struct Step {
    bool is_conv;
    bool fused;  // a conv followed by `add` (one of whose inputs is conv.out, never written)
    bool split;  // shared by the workers (else worker 0 runs it whole)
    ConvStep conv;
    AddStep add;
    kernels::FusedAdd fused_add;  // when fused: add.params and which input conv.out is
    bool is_d2s = false;          // never split (a copy)
    DepthToSpaceStep d2s{};
    std::uint32_t out() const noexcept {
      return is_d2s ? d2s.out : is_conv && !fused ? conv.out : add.out;
    }
  };

  GraphRunner() = default;
  void plan_steps(const ModelFile& model);
  void plan_arena(ArenaPlan plan);
  void pack_weights(const ModelFile& model);
  void fuse_steps(const RunnerOptions& options);
  void plan_split(const RunnerOptions& options);

  std::span<std::int8_t> tensor_mut(std::uint32_t t) noexcept;
  std::span<std::byte> scratch(std::size_t shift = 0) noexcept;  // a worker's view from `shift` on
  static std::uint32_t other_input(const Step& s) noexcept;
  Result<std::span<const std::int8_t>> run_frame(std::span<const std::uint8_t> rgb);
  void run_step(const Step& s) noexcept;
  void run_alone(std::span<const std::uint8_t> rgb) noexcept;
  void run_on_workers(std::span<const std::uint8_t> rgb) noexcept;
  void run_steps(std::uint32_t worker, std::uint32_t workers) noexcept;
  static void run_steps_job(void* self, std::uint32_t worker) noexcept;

  std::int32_t height_ = 0, width_ = 0;
  bool input_is_tensor_ = false;  // InputKind::kInt8Tensor: run_tensor() fills tensor 0
  kernels::Isa isa_{};
  std::vector<Tensor> tensors_;
  std::vector<Step> steps_;
  std::uint32_t latent_ = 0;
  Buffer arena_;
  std::size_t arena_size_ = 0;
  std::size_t scratch_offset_ = 0, scratch_size_ = 0;
  Buffer packed_;
  std::size_t packed_size_ = 0;
  std::uint64_t macs_ = 0;
  std::uint32_t threads_ = 1;
  std::span<const std::uint8_t> rgb_;  // the frame run() is working on (read by the workers)
  std::unique_ptr<WorkerPool, PoolDelete> pool_;  // null when threads = 1 or no op is split
  bool measured_fallback_ = false;
  bool ran_on_workers_ = false;
  MeasuredFallback fallback_;  // fed each frame's wall time when measured_fallback_
};

}  // namespace edgegrasp::int8::model
