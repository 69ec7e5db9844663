#include "edgegrasp/int8/model/graph_runner.hpp"

#include <algorithm>
#include <chrono>
#include <new>
#include <string>

#include "edgegrasp/int8/kernels/add.hpp"
#include "edgegrasp/int8/kernels/reference/depth_to_space.hpp"
#include "edgegrasp/int8/model/preprocess.hpp"
#include "edgegrasp/int8/model/worker_pool.hpp"

namespace edgegrasp::int8::model {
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

// How far apart (bytes) two neighbouring workers' views of the one conv scratch start: the padded
// rows both read (k_h − stride_h at each boundary), rounded up to the kernels' alignment. Worker w
// views the scratch from w times this on and pads only the rows its output rows read there, so the
// workers' padded rows never overlap (tested: conv2d_rows reads only conv2d_rows_input's rows).
std::size_t worker_scratch_step(const kernels::Conv2dParams& p, kernels::Isa isa) noexcept {
  const std::int32_t shared_rows = std::max(0, p.k_h - p.stride_h);
  const std::size_t row_bytes = kernels::conv2d_scratch_bytes(p, isa) /
                                static_cast<std::size_t>(kernels::conv2d_padded_rows(p));
  return align_up(static_cast<std::size_t>(shared_rows) * row_bytes);
}

std::string size_text(std::int32_t h, std::int32_t w) {
  return std::to_string(h) + "x" + std::to_string(w);
}

}  // namespace

// A fused step's ADD input that is not the conv's output.
std::uint32_t GraphRunner::other_input(const Step& s) noexcept {
  return s.fused_add.conv_is_in1 ? s.add.in2 : s.add.in1;
}

void GraphRunner::AlignedFree::operator()(std::byte* p) const noexcept {
  ::operator delete[](p, std::align_val_t{kAlign});
}

void GraphRunner::PoolDelete::operator()(WorkerPool* p) const noexcept {
  delete p;
}

std::uint32_t GraphRunner::fused_ops() const noexcept {
  return static_cast<std::uint32_t>(
      std::count_if(steps_.begin(), steps_.end(), [](const Step& s) { return s.fused; }));
}

std::uint32_t GraphRunner::split_ops() const noexcept {
  if (!pool_) return 0;
  std::uint32_t ops = 0;
  for (const Step& s : steps_) ops += s.split ? (s.fused ? 2u : 1u) : 0u;
  return ops;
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
  auto shapes = plan_tensor_shapes(model, height, width);
  if (!shapes) return shapes.error();
  GraphRunner r;
  r.height_ = height;
  r.width_ = width;
  r.isa_ = isa;
  r.threads_ = options.threads;
  r.measured_fallback_ = options.measured_fallback;
  r.tensors_.resize(model.tensors.size());
  r.input_is_tensor_ = model.input_kind == InputKind::kInt8Tensor;
  for (std::size_t t = 0; t < r.tensors_.size(); ++t) r.tensors_[t].shape = (*shapes)[t];
  r.plan_steps(model);
  r.pack_weights(model);  // before fuse_steps: it reads step i as model op i
  r.fuse_steps(options);
  r.plan_split(options);  // before the arena: a split conv's workers need scratch views
  r.plan_arena(options.plan);
  return r;
}

Result<std::vector<TensorShape>> plan_tensor_shapes(const ModelFile& model, std::int32_t height,
                                                    std::int32_t width) {
  if (height < 1 || width < 1 || height > 8192 || width > 8192) {
    return Error{ErrorCode::kInvalidArgument, "arguments",
                 "input size " + size_text(height, width) + " outside 1..8192"};
  }
  std::vector<TensorShape> shapes(model.tensors.size());
  const std::int32_t f = model.downsample;
  const bool pad = model.pad_rule == PadRule::kReplicateToMultiple;
  shapes[0] = {pad ? (height + f - 1) / f * f : height, pad ? (width + f - 1) / f * f : width,
               static_cast<std::int32_t>(model.tensors[0].channels)};
  // In op order: the loader guarantees every input is written before it is read.
  for (std::size_t i = 0; i < model.ops.size(); ++i) {
    const std::string where = "op " + std::to_string(i);
    if (const auto* conv = std::get_if<ConvOp>(&model.ops[i])) {
      kernels::Conv2dParams p = conv->params;
      const TensorShape in = shapes[conv->in_tensor];
      p.in_h = in.h;
      p.in_w = in.w;
      const std::int32_t oh = kernels::conv2d_out_h(p);
      const std::int32_t ow = kernels::conv2d_out_w(p);
      if (oh < 1 || ow < 1) {
        return Error{ErrorCode::kUnsupportedShape, where,
                     "output of a " + size_text(in.h, in.w) + " input would be empty"};
      }
      if (!kernels::conv2d_is_valid(p, conv->views())) {
        return Error{ErrorCode::kUnsupportedShape, where, "parameters not valid for the kernels"};
      }
      shapes[conv->out_tensor] = {oh, ow, p.out_ch};
    } else if (const auto* d2s = std::get_if<DepthToSpaceOp>(&model.ops[i])) {
      kernels::DepthToSpaceParams p = d2s->params;
      const TensorShape in = shapes[d2s->in_tensor];
      p.in_h = in.h;
      p.in_w = in.w;
      if (!kernels::depth_to_space_is_valid(p) || in.h * p.block > 8192 || in.w * p.block > 8192) {
        return Error{ErrorCode::kUnsupportedShape, where,
                     "DEPTH_TO_SPACE of a " + size_text(in.h, in.w) + " input is too large"};
      }
      shapes[d2s->out_tensor] = {in.h * p.block, in.w * p.block, p.out_ch};
    } else {
      const auto& add = std::get<AddOp>(model.ops[i]);
      const TensorShape a = shapes[add.in1_tensor];
      const TensorShape b = shapes[add.in2_tensor];
      if (a.h != b.h || a.w != b.w || a.c != b.c) {
        return Error{ErrorCode::kUnsupportedShape, where, "ADD inputs have different shapes"};
      }
      shapes[add.out_tensor] = a;
    }
  }
  return shapes;
}

Result<TensorShape> plan_latent_shape(const ModelFile& model, std::int32_t height,
                                      std::int32_t width) {
  auto shapes = plan_tensor_shapes(model, height, width);
  if (!shapes) return shapes.error();
  return (*shapes)[model.latent_op().out_tensor];
}

// Every op's step over the planned shapes (plan_tensor_shapes): its parameters at those sizes,
// its packed-weight block, the kernels' largest scratch and the MAC count.
void GraphRunner::plan_steps(const ModelFile& model) {
  std::size_t packed_total = 0;
  for (std::size_t i = 0; i < model.ops.size(); ++i) {
    Step s{};
    if (const auto* conv = std::get_if<ConvOp>(&model.ops[i])) {
      s.is_conv = true;
      s.conv.params = conv->params;
      const TensorShape in = tensors_[conv->in_tensor].shape;
      s.conv.params.in_h = in.h;
      s.conv.params.in_w = in.w;
      s.conv.in = conv->in_tensor;
      s.conv.out = conv->out_tensor;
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
    } else {
      const auto& add = std::get<AddOp>(model.ops[i]);
      s.is_conv = false;
      s.add = {add.params, add.in1_tensor, add.in2_tensor, add.out_tensor};
    }
    steps_.push_back(s);
  }
  latent_ = model.latent_op().out_tensor;
  packed_size_ = packed_total;
}

// Places every tensor in the arena (first fit, in op order) and the scratch after them, with
// room for the workers' shifted views of it if a conv is split (worker_scratch_step).
void GraphRunner::plan_arena(ArenaPlan plan) {
  // Lifetimes: a tensor lives from the op that writes it (tensor 0: before op 0) to the last op
  // that reads it; the latent lives to the end.
  const std::size_t n_ops = steps_.size();
  std::vector<std::size_t> last_use(tensors_.size(), 0);
  for (std::size_t i = 0; i < n_ops; ++i) {
    const Step& s = steps_[i];
    if (s.fused) {  // its conv.out is no tensor: it gets no block
      last_use[s.conv.in] = i;
      last_use[other_input(s)] = i;
    } else if (s.is_conv) {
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
    place(s.out());
    if (plan == ArenaPlan::kReuse) {
      std::erase_if(live, [i](const Block& b) { return b.last_use <= i; });
    }
  }
  std::size_t step = 0;
  for (const Step& s : steps_) {
    if (s.is_conv && s.split) step = std::max(step, worker_scratch_step(s.conv.params, isa_));
  }
  scratch_offset_ = peak;
  arena_size_ = peak + align_up(scratch_size_) + step * (threads_ - 1);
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

// A CONV2D and the next op, an ADD, become one fused step when the ADD is the only reader of the
// conv's output and that output is not the latent. The ADD's other input was written before the
// conv runs (it is an input of a later op, written by an earlier one: the loader's order).
void GraphRunner::fuse_steps(const RunnerOptions& options) {
  if (!options.fuse_conv_add || options.plan != ArenaPlan::kReuse) return;
  std::vector<std::uint32_t> readers(tensors_.size(), 0);
  for (const Step& s : steps_) {
    if (s.is_conv) {
      ++readers[s.conv.in];
    } else if (s.is_d2s) {
      ++readers[s.d2s.in];
    } else {
      ++readers[s.add.in1];
      ++readers[s.add.in2];
    }
  }
  std::vector<Step> fused;
  fused.reserve(steps_.size());
  for (std::size_t i = 0; i < steps_.size(); ++i) {
    Step s = steps_[i];
    if (s.is_conv && i + 1 < steps_.size() && !steps_[i + 1].is_conv && !steps_[i + 1].is_d2s &&
        s.conv.out != latent_ && readers[s.conv.out] == 1) {
      const AddStep& add = steps_[i + 1].add;
      if ((add.in1 == s.conv.out) != (add.in2 == s.conv.out)) {
        s.fused = true;
        s.add = add;
        s.fused_add = {add.params, add.in1 == s.conv.out};
        ++i;  // the ADD is part of this step
      }
    }
    fused.push_back(s);
  }
  steps_ = std::move(fused);
}

// Which ops the workers share; the pool exists only if some op is split.
void GraphRunner::plan_split(const RunnerOptions& options) {
  if (options.threads == 1) return;
  bool any = false;
  for (Step& s : steps_) {
    if (s.is_d2s) continue;  // a copy: worker 0 runs it whole
    const std::uint64_t add_work = tensors_[s.add.out].shape.elements() * kAddElementWork;
    const std::uint64_t work =
        s.is_conv ? conv_macs(s.conv.params) + (s.fused ? add_work : 0) : add_work;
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

std::span<std::byte> GraphRunner::scratch(std::size_t shift) noexcept {
  return {arena_.get() + scratch_offset_ + shift, scratch_size_};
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
  ran_on_workers_ = !measured_fallback_ || fallback_.next_on_workers();
  const auto t0 = std::chrono::steady_clock::now();
  if (ran_on_workers_) {
    run_on_workers(rgb);
  } else {
    run_alone(rgb);
  }
  if (measured_fallback_) {
    fallback_.record(
        ran_on_workers_,
        std::chrono::duration<double, std::nano>(std::chrono::steady_clock::now() - t0).count());
  }
  return tensor(latent_);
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
  if (s.fused) {
    kernels::conv2d_add(
        s.conv.params, isa_, {packed_.get() + s.conv.packed_offset, s.conv.packed_size},
        tensor(s.conv.in), s.fused_add, tensor(other_input(s)), tensor_mut(s.add.out), scratch());
  } else if (s.is_conv) {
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

// One worker's part of the frame. A split op writes disjoint rows/elements; a sync() publishes
// them before any worker reads them (the next op reads whole tensors), so a frame has one sync()
// after the preprocessing and one after each split op. A split conv needs none inside: each
// worker pads the input rows its own output rows read into its own view of the scratch
// (worker_scratch_step), which no other worker's rows overlap. Ops too small to
// split run on worker 0 alone, back to back, with one sync() before the next split op reads their
// output. Every worker makes the same sync() calls: they depend on the ops' split flags only.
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
      const Range rows = share(kernels::conv2d_out_h(p), w, workers);
      const auto begin = static_cast<std::int32_t>(rows.begin);
      const auto end = static_cast<std::int32_t>(rows.end);
      const kernels::RowRange pad = kernels::conv2d_rows_input(p, begin, end);
      const std::span<std::byte> view = scratch(w * worker_scratch_step(p, isa_));
      kernels::conv2d_pad(p, isa_, tensor(s.conv.in), view, pad.begin, pad.end);
      const std::span<const std::byte> packed{packed_.get() + s.conv.packed_offset,
                                              s.conv.packed_size};
      if (s.fused) {
        kernels::conv2d_rows_add(p, isa_, packed, view, s.fused_add, tensor(other_input(s)),
                                 tensor_mut(s.add.out), begin, end);
      } else {
        kernels::conv2d_rows(p, isa_, packed, view, tensor_mut(s.conv.out), begin, end);
      }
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

}  // namespace edgegrasp::int8::model
