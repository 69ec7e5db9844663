#pragma once
// The graph runner: runs a loaded model's ops over one arena planned when the Encoder is created.
// After create(), encode() allocates nothing: every tensor, the preprocessed input and the
// kernels' scratch live in the arena; packed weights live in a second buffer made at create().

#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "edgegrasp/edge_fw/kernels/conv2d.hpp"
#include "edgegrasp/edge_fw/model/model_file.hpp"

namespace edgegrasp::edge_fw::model {

class WorkerPool;

struct TensorShape {
  std::int32_t h = 0, w = 0, c = 0;
  std::size_t elements() const noexcept {
    return static_cast<std::size_t>(h) * static_cast<std::size_t>(w) * static_cast<std::size_t>(c);
  }
};

class Encoder {
 public:
  // Plans every tensor's shape for height×width RGB frames, packs the weights for `isa` and lays
  // out the arena. Refuses (nullopt, reason in *error) a size for which some shape is empty or
  // an ADD's inputs disagree. kReuse shares arena memory between tensors whose lifetimes do not
  // overlap; kKeepAll gives every tensor its own block (so tensor() shows all of them afterwards).
  // `threads` (1..kMaxThreads) workers share each op: a conv's padded-input rows, then its
  // output rows, and an ADD's elements, are split in contiguous ranges, with a barrier between
  // phases. The pool (threads − 1 threads; the caller is worker 0) is made here, once. Workers
  // need no scratch of their own: they fill disjoint rows of the one padded input, and the
  // kernels keep their accumulators in registers. threads = 1 runs today's path, no pool.
  // Every thread count gives bit-identical output.
  enum class Plan : std::uint8_t { kReuse, kKeepAll };
  static constexpr std::uint32_t kMaxThreads = 64;
  static std::optional<Encoder> create(const ModelFile& model, std::int32_t height,
                                       std::int32_t width, kernels::Isa isa, std::string* error,
                                       Plan plan = Plan::kReuse, std::uint32_t threads = 1);

  // One frame: rgb is height×width×3 uint8. Returns the latent (NHWC int8, latent_shape()), a
  // view into the arena valid until the next call. An rgb of the wrong size returns an empty span.
  std::span<const std::int8_t> encode(std::span<const std::uint8_t> rgb) noexcept;

  // The tensor `t` of the last encode() (for op-by-op comparisons), NHWC. With Plan::kReuse only
  // the latent is sure to survive the frame.
  std::span<const std::int8_t> tensor(std::uint32_t t) const noexcept;
  TensorShape tensor_shape(std::uint32_t t) const noexcept { return tensors_[t].shape; }
  TensorShape latent_shape() const noexcept { return tensors_[latent_].shape; }
  std::int32_t input_height() const noexcept { return height_; }
  std::int32_t input_width() const noexcept { return width_; }

  kernels::Isa isa() const noexcept { return isa_; }
  std::uint32_t threads() const noexcept;
  std::size_t arena_bytes() const noexcept { return arena_size_; }
  std::size_t packed_weight_bytes() const noexcept { return packed_size_; }
  std::size_t scratch_bytes() const noexcept { return scratch_size_; }
  std::uint64_t macs() const noexcept { return macs_; }  // multiply-accumulates per frame

 private:
  struct AlignedFree {
    void operator()(std::byte* p) const noexcept;
  };
  struct PoolDelete {  // WorkerPool stays out of this header (it pulls in <thread>, <barrier>)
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
  struct Step {
    bool is_conv;
    ConvStep conv;
    AddStep add;
  };

  Encoder() = default;
  std::span<std::int8_t> tensor_mut(std::uint32_t t) noexcept;
  void run_steps(std::uint32_t worker, std::uint32_t workers) noexcept;
  static void run_steps_job(void* self, std::uint32_t worker) noexcept;

  std::int32_t height_ = 0, width_ = 0;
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
  std::unique_ptr<WorkerPool, PoolDelete> pool_;  // null when threads = 1
};

}  // namespace edgegrasp::edge_fw::model
