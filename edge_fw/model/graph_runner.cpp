#include "edgegrasp/edge_fw/model/graph_runner.hpp"

#include <algorithm>
#include <chrono>
#include <new>
#include <string>

#include "edgegrasp/edge_fw/kernels/add.hpp"
#include "edgegrasp/edge_fw/kernels/reference/depth_to_space.hpp"
#include "edgegrasp/edge_fw/model/preprocess.hpp"
#include "edgegrasp/edge_fw/model/worker_pool.hpp"

namespace edgegrasp::edge_fw::model {
namespace {

constexpr std::size_t kAlign = kernels::kKernelAlignment;
constexpr std::size_t align_up(std::size_t n) noexcept {
  return (n + kAlign - 1) / kAlign * kAlign;
}

// A live block of the arena: [offset, offset + size) holds a tensor until op `last_use` is done.
struct Block {
  std::size_t offset, size;
  std::size_t last_use;
  std::uint32_t tensor;
};

// Lowest offset where `size` bytes overlap none of the live blocks (first fit).
std::size_t first_fit(const std::vector<Block>& live, std::size_t size) {
  std::vector<Block> sorted = live;
  std::sort(sorted.begin(), sorted.end(),
            [](const Block& a, const Block& b) { return a.offset < b.offset; });
  std::size_t candidate = 0;
  for (const Block& b : sorted) {
    if (candidate + size <= b.offset) break;
    candidate = std::max(candidate, b.offset + b.size);
  }
  return candidate;
}

// Worker w's share [begin, end) of n items split over `workers` contiguous ranges (sizes differ
// by at most one; empty when n < workers).
struct Range {
  std::int64_t begin, end;
};
constexpr Range share(std::int64_t n, std::uint32_t w, std::uint32_t workers) noexcept {
  return {n * w / workers, n * (w + 1) / workers};
}

std::uint64_t conv_macs(const kernels::Conv2dParams& p) noexcept {
  return static_cast<std::uint64_t>(kernels::conv2d_out_h(p)) *
         static_cast<std::uint64_t>(kernels::conv2d_out_w(p)) *
         static_cast<std::uint64_t>(p.out_ch) * static_cast<std::uint64_t>(p.k_h * p.k_w * p.in_ch);
}

std::string size_text(std::int32_t h, std::int32_t w) {
  return std::to_string(h) + "x" + std::to_string(w);
}

}  // namespace

void GraphRunner::AlignedFree::operator()(std::byte* p) const noexcept {
  ::operator delete[](p, std::align_val_t{kAlign});
}

void GraphRunner::PoolDelete::operator()(WorkerPool* p) const noexcept {
  delete p;
}

std::uint32_t GraphRunner::split_ops() const noexcept {
  if (!pool_) return 0;
  return static_cast<std::uint32_t>(
      std::count_if(steps_.begin(), steps_.end(), [](const Step& s) { return s.split; }));
}

GraphRunner::Buffer GraphRunner::allocate(std::size_t bytes) {
  auto* p = static_cast<std::byte*>(
      ::operator new[](std::max<std::size_t>(bytes, kAlign), std::align_val_t{kAlign}));
  return Buffer(p);
}

Result<GraphRunner> GraphRunner::create(const ModelFile& model, std::int32_t height,
                                        std::int32_t width, kernels::Isa isa,
                                        const RunnerOptions& options) {
  if (height < 1 || width < 1 || height > 8192 || width > 8192) {
    return Error{ErrorCode::kInvalidArgument, "arguments",
                 "input size " + size_text(height, width) + " outside 1..8192"};
  }
  if (options.threads < 1 || options.threads > kMaxThreads) {
    return Error{ErrorCode::kInvalidArgument, "arguments",
                 "threads " + std::to_string(options.threads) + " outside 1.." +
                     std::to_string(kMaxThreads)};
  }
  GraphRunner r;
  r.height_ = height;
  r.width_ = width;
  r.isa_ = isa;
  r.threads_ = options.threads;
  r.measured_fallback_ = options.measured_fallback;
  const std::int32_t f = model.downsample;
  const bool pad = model.pad_rule == PadRule::kReplicateToMultiple;
  r.tensors_.resize(model.tensors.size());
  r.input_is_tensor_ = model.input_kind == InputKind::kInt8Tensor;
  r.tensors_[0].shape = {pad ? (height + f - 1) / f * f : height,
                         pad ? (width + f - 1) / f * f : width,
                         static_cast<std::int32_t>(model.tensors[0].channels)};
  if (auto refused = r.plan_steps(model)) return std::move(*refused);
  r.plan_arena(options.plan);
  r.pack_weights(model);
  r.plan_split(options);
  return r;
}

// Every op's shapes in op order (the loader guarantees every input is written before it is
// read), its packed-weight block, the kernels' largest scratch and the MAC count.
std::optional<Error> GraphRunner::plan_steps(const ModelFile& model) {
  std::size_t packed_total = 0;
  for (std::size_t i = 0; i < model.ops.size(); ++i) {
    Step s{};
    const std::string where = "op " + std::to_string(i);
    if (const auto* conv = std::get_if<ConvOp>(&model.ops[i])) {
      s.is_conv = true;
      s.conv.params = conv->params;
      const TensorShape in = tensors_[conv->in_tensor].shape;
      s.conv.params.in_h = in.h;
      s.conv.params.in_w = in.w;
      s.conv.in = conv->in_tensor;
      s.conv.out = conv->out_tensor;
      const std::int32_t oh = kernels::conv2d_out_h(s.conv.params);
      const std::int32_t ow = kernels::conv2d_out_w(s.conv.params);
      if (oh < 1 || ow < 1) {
        return Error{ErrorCode::kUnsupportedShape, where,
                     "output of a " + size_text(in.h, in.w) + " input would be empty"};
      }
      if (!kernels::conv2d_is_valid(s.conv.params, conv->views())) {
        return Error{ErrorCode::kUnsupportedShape, where, "parameters not valid for the kernels"};
      }
      tensors_[conv->out_tensor].shape = {oh, ow, s.conv.params.out_ch};
      s.conv.packed_offset = packed_total;
      s.conv.packed_size = kernels::conv2d_packed_bytes(s.conv.params, isa_);
      packed_total += align_up(s.conv.packed_size);
      scratch_size_ = std::max(scratch_size_, kernels::conv2d_scratch_bytes(s.conv.params, isa_));
      macs_ += conv_macs(s.conv.params);
    } else if (const auto* d2s = std::get_if<DepthToSpaceOp>(&model.ops[i])) {
      s.is_d2s = true;
      s.d2s = {d2s->params, d2s->in_tensor, d2s->out_tensor};
      const TensorShape in = tensors_[d2s->in_tensor].shape;
      s.d2s.params.in_h = in.h;
      s.d2s.params.in_w = in.w;
      if (!kernels::depth_to_space_is_valid(s.d2s.params) || in.h * s.d2s.params.block > 8192 ||
          in.w * s.d2s.params.block > 8192) {
        return Error{ErrorCode::kUnsupportedShape, where,
                     "DEPTH_TO_SPACE of a " + size_text(in.h, in.w) + " input is too large"};
      }
      tensors_[d2s->out_tensor].shape = {in.h * s.d2s.params.block, in.w * s.d2s.params.block,
                                         s.d2s.params.out_ch};
    } else {
      const auto& add = std::get<AddOp>(model.ops[i]);
      s.is_conv = false;
      s.add = {add.params, add.in1_tensor, add.in2_tensor, add.out_tensor};
      const TensorShape a = tensors_[add.in1_tensor].shape;
      const TensorShape b = tensors_[add.in2_tensor].shape;
      if (a.h != b.h || a.w != b.w || a.c != b.c) {
        return Error{ErrorCode::kUnsupportedShape, where, "ADD inputs have different shapes"};
      }
      tensors_[add.out_tensor].shape = a;
    }
    steps_.push_back(s);
  }
  latent_ = model.latent_op().out_tensor;
  packed_size_ = packed_total;
  return std::nullopt;
}

// Places every tensor in the arena (first fit, in op order) and the scratch after them.
void GraphRunner::plan_arena(ArenaPlan plan) {
  // Lifetimes: a tensor lives from the op that writes it (tensor 0: before op 0) to the last op
  // that reads it; the latent lives to the end.
  const std::size_t n_ops = steps_.size();
  std::vector<std::size_t> last_use(tensors_.size(), 0);
  for (std::size_t i = 0; i < n_ops; ++i) {
    const Step& s = steps_[i];
    if (s.is_conv) {
      last_use[s.conv.in] = i;
    } else if (s.is_d2s) {
      last_use[s.d2s.in] = i;
    } else {
      last_use[s.add.in1] = i;
      last_use[s.add.in2] = i;
    }
  }
  last_use[latent_] = n_ops;

  // An op's output never overlaps its inputs (they are live).
  std::vector<Block> live;
  std::size_t peak = 0;
  const auto place = [&](std::uint32_t t) {
    const std::size_t size = align_up(tensors_[t].shape.elements());
    const std::size_t off = first_fit(live, size);
    tensors_[t].offset = off;
    live.push_back({off, size, last_use[t], t});
    peak = std::max(peak, off + size);
  };
  place(0);
  for (std::size_t i = 0; i < n_ops; ++i) {
    const Step& s = steps_[i];
    place(s.is_conv ? s.conv.out : s.is_d2s ? s.d2s.out : s.add.out);
    if (plan == ArenaPlan::kReuse) {
      std::erase_if(live, [i](const Block& b) { return b.last_use <= i; });
    }
  }
  scratch_offset_ = peak;
  arena_size_ = peak + align_up(scratch_size_);
  arena_ = allocate(arena_size_);
}

void GraphRunner::pack_weights(const ModelFile& model) {
  packed_ = allocate(packed_size_);
  for (std::size_t i = 0; i < steps_.size(); ++i) {
    const Step& s = steps_[i];
    if (!s.is_conv) continue;
    const auto& conv = std::get<ConvOp>(model.ops[i]);
    kernels::conv2d_pack(s.conv.params, conv.views(), isa_,
                         {packed_.get() + s.conv.packed_offset, s.conv.packed_size});
  }
}

// Which ops the workers share; the pool exists only if some op is split.
void GraphRunner::plan_split(const RunnerOptions& options) {
  if (options.threads == 1) return;
  bool any = false;
  for (Step& s : steps_) {
    if (s.is_d2s) continue;  // a copy: worker 0 runs it whole
    const std::uint64_t work = s.is_conv ? conv_macs(s.conv.params)
                                         : tensors_[s.add.out].shape.elements() * kAddElementWork;
    s.split = work >= options.min_split_work * options.threads;
    any = any || s.split;
  }
  if (any) pool_.reset(new WorkerPool(options.threads));
}

std::span<std::int8_t> GraphRunner::tensor_mut(std::uint32_t t) noexcept {
  return {static_cast<std::int8_t*>(static_cast<void*>(arena_.get() + tensors_[t].offset)),
          tensors_[t].shape.elements()};
}

std::span<const std::int8_t> GraphRunner::tensor(std::uint32_t t) const noexcept {
  return {
      static_cast<const std::int8_t*>(static_cast<const void*>(arena_.get() + tensors_[t].offset)),
      tensors_[t].shape.elements()};
}

std::span<std::byte> GraphRunner::scratch() noexcept {
  return {arena_.get() + scratch_offset_, scratch_size_};
}

Result<std::span<const std::int8_t>> GraphRunner::run(std::span<const std::uint8_t> rgb) {
  if (input_is_tensor_) {
    return Error{ErrorCode::kInvalidArgument, "input",
                 "the model's input is an int8 tensor (input_kind 1): use run_tensor()"};
  }
  const std::size_t want = static_cast<std::size_t>(height_) * static_cast<std::size_t>(width_) * 3;
  if (rgb.size() != want) {
    return Error{ErrorCode::kInvalidArgument, "input",
                 "image of " + std::to_string(rgb.size()) + " bytes, expected " +
                     size_text(height_, width_) + "x3"};
  }
  return run_frame(rgb);
}

Result<std::span<const std::int8_t>> GraphRunner::run_tensor(std::span<const std::int8_t> input) {
  if (!input_is_tensor_) {
    return Error{ErrorCode::kInvalidArgument, "input",
                 "the model's input is the RGB image (input_kind 0): use run()"};
  }
  const TensorShape in = tensors_[0].shape;
  if (input.size() != in.elements()) {
    return Error{ErrorCode::kInvalidArgument, "input",
                 "tensor of " + std::to_string(input.size()) + " values, expected " +
                     size_text(in.h, in.w) + "x" + std::to_string(in.c)};
  }
  std::copy(input.begin(), input.end(), tensor_mut(0).begin());
  return run_frame({});
}

// One frame after the input checks; `rgb` is empty when tensor 0 already holds an int8 input.
Result<std::span<const std::int8_t>> GraphRunner::run_frame(std::span<const std::uint8_t> rgb) {
  if (!pool_) {
    run_alone(rgb);
    return tensor(latent_);
  }
  ran_on_workers_ = choose_workers();
  const auto t0 = std::chrono::steady_clock::now();
  if (ran_on_workers_) {
    run_on_workers(rgb);
  } else {
    run_alone(rgb);
  }
  if (measured_fallback_) {
    const double ns =
        std::chrono::duration<double, std::nano>(std::chrono::steady_clock::now() - t0).count();
    double& mean = frame_ns_[ran_on_workers_ ? 1 : 0];
    mean = mean == 0.0 ? ns : mean + (ns - mean) / 8;  // about the last 8 frames of this mode
    ++frames_;
  }
  return tensor(latent_);
}

// The measured fallback: frames 0..7 alternate the two modes; afterwards the faster runs, and
// every 32nd frame the other one, so a change of load is seen within ~32 frames at a cost of
// 1/32 of the difference.
bool GraphRunner::choose_workers() const noexcept {
  if (!measured_fallback_) return true;
  if (frames_ < 8) return frames_ % 2 == 0;
  const bool workers_faster = frame_ns_[1] < frame_ns_[0];
  return frames_ % 32 == 0 ? !workers_faster : workers_faster;
}

void GraphRunner::run_alone(std::span<const std::uint8_t> rgb) noexcept {
  const TensorShape in = tensors_[0].shape;
  if (!input_is_tensor_) preprocess_rgb(rgb, height_, width_, in.h, in.w, tensor_mut(0));
  for (const Step& s : steps_) run_step(s);
}

void GraphRunner::run_on_workers(std::span<const std::uint8_t> rgb) noexcept {
  rgb_ = rgb;
  pool_->run(&GraphRunner::run_steps_job, this);
  rgb_ = {};
}

// One op, whole, on the calling thread.
void GraphRunner::run_step(const Step& s) noexcept {
  if (s.is_conv) {
    kernels::conv2d(s.conv.params, isa_, {packed_.get() + s.conv.packed_offset, s.conv.packed_size},
                    tensor(s.conv.in), tensor_mut(s.conv.out), scratch());
  } else if (s.is_d2s) {
    kernels::reference::depth_to_space(s.d2s.params, tensor(s.d2s.in), tensor_mut(s.d2s.out));
  } else {
    kernels::add(s.add.params, isa_, tensor(s.add.in1), tensor(s.add.in2), tensor_mut(s.add.out));
  }
}

void GraphRunner::run_steps_job(void* self, std::uint32_t worker) noexcept {
  auto* r = static_cast<GraphRunner*>(self);
  r->run_steps(worker, r->pool_->size());
}

// One worker's part of the frame. Each phase of a split op writes disjoint rows/elements; a
// sync() publishes them before any worker reads them (the next phase reads whole tensors) and
// before worker 0 reuses the scratch. Ops too small to split run on worker 0 alone, back to
// back, with one sync() before the next split op reads their output. Every worker makes the
// same sync() calls: they depend on the ops' split flags only.
void GraphRunner::run_steps(std::uint32_t w, std::uint32_t workers) noexcept {
  const TensorShape in = tensors_[0].shape;
  const Range pre = share(in.h, w, workers);
  if (!input_is_tensor_) {
    preprocess_rgb_rows(rgb_, height_, width_, in.w, tensor_mut(0),
                        static_cast<std::int32_t>(pre.begin), static_cast<std::int32_t>(pre.end));
  }
  bool shared_writes = true;  // since the last sync(), every worker wrote (preprocessing, an op)
  bool solo_writes = false;   // since the last sync(), worker 0 ran ops alone
  for (const Step& s : steps_) {
    if (shared_writes || (s.split && solo_writes)) {
      pool_->sync();
      shared_writes = solo_writes = false;
    }
    if (!s.split) {
      if (w == 0) run_step(s);
      solo_writes = true;
      continue;
    }
    if (s.is_conv) {
      const kernels::Conv2dParams& p = s.conv.params;
      const Range pad = share(kernels::conv2d_padded_rows(p), w, workers);
      kernels::conv2d_pad(p, isa_, tensor(s.conv.in), scratch(),
                          static_cast<std::int32_t>(pad.begin), static_cast<std::int32_t>(pad.end));
      pool_->sync();
      const Range rows = share(kernels::conv2d_out_h(p), w, workers);
      kernels::conv2d_rows(p, isa_, {packed_.get() + s.conv.packed_offset, s.conv.packed_size},
                           scratch(), tensor_mut(s.conv.out), static_cast<std::int32_t>(rows.begin),
                           static_cast<std::int32_t>(rows.end));
    } else {
      // Element ranges in whole 64-byte lines, so no two workers write one cache line.
      const std::size_t n = tensors_[s.add.out].shape.elements();
      const Range lines = share(static_cast<std::int64_t>((n + 63) / 64), w, workers);
      const std::size_t begin = std::min(n, static_cast<std::size_t>(lines.begin) * 64);
      const std::size_t end = std::min(n, static_cast<std::size_t>(lines.end) * 64);
      kernels::add(s.add.params, isa_, tensor(s.add.in1).subspan(begin, end - begin),
                   tensor(s.add.in2).subspan(begin, end - begin),
                   tensor_mut(s.add.out).subspan(begin, end - begin));
    }
    shared_writes = true;
  }
}

}  // namespace edgegrasp::edge_fw::model
