#include "edgegrasp/edge_fw/model/encoder.hpp"

#include <algorithm>
#include <new>

#include "edgegrasp/edge_fw/kernels/add.hpp"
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

}  // namespace

void Encoder::AlignedFree::operator()(std::byte* p) const noexcept {
  ::operator delete[](p, std::align_val_t{kAlign});
}

void Encoder::PoolDelete::operator()(WorkerPool* p) const noexcept {
  delete p;
}

std::uint32_t Encoder::threads() const noexcept {
  return pool_ ? pool_->size() : 1;
}

Encoder::Buffer Encoder::allocate(std::size_t bytes) {
  auto* p = static_cast<std::byte*>(
      ::operator new[](std::max<std::size_t>(bytes, kAlign), std::align_val_t{kAlign}));
  return Buffer(p);
}

std::optional<Encoder> Encoder::create(const ModelFile& model, std::int32_t height,
                                       std::int32_t width, kernels::Isa isa, std::string* error,
                                       Plan plan, std::uint32_t threads) {
  const auto fail = [error](std::string why) -> std::optional<Encoder> {
    if (error != nullptr) *error = std::move(why);
    return std::nullopt;
  };
  if (height < 1 || width < 1 || height > 8192 || width > 8192) {
    return fail("input size " + std::to_string(height) + "x" + std::to_string(width) +
                " outside 1..8192");
  }
  if (threads < 1 || threads > kMaxThreads) {
    return fail("threads " + std::to_string(threads) + " outside 1.." +
                std::to_string(kMaxThreads));
  }
  Encoder e;
  e.height_ = height;
  e.width_ = width;
  e.isa_ = isa;
  const std::int32_t f = model.downsample;
  const bool pad = model.pad_rule == PadRule::kReplicateToMultiple;
  e.tensors_.resize(model.tensors.size());
  e.tensors_[0].shape = {pad ? (height + f - 1) / f * f : height,
                         pad ? (width + f - 1) / f * f : width, 3};

  // Shapes, in op order (the loader guarantees every input is written before it is read).
  std::size_t packed_total = 0;
  for (std::size_t i = 0; i < model.ops.size(); ++i) {
    Step s{};
    const std::string where = "op " + std::to_string(i);
    if (const auto* conv = std::get_if<ConvOp>(&model.ops[i])) {
      s.is_conv = true;
      s.conv.params = conv->params;
      const TensorShape in = e.tensors_[conv->in_tensor].shape;
      s.conv.params.in_h = in.h;
      s.conv.params.in_w = in.w;
      s.conv.in = conv->in_tensor;
      s.conv.out = conv->out_tensor;
      const std::int32_t oh = kernels::conv2d_out_h(s.conv.params);
      const std::int32_t ow = kernels::conv2d_out_w(s.conv.params);
      if (oh < 1 || ow < 1) {
        return fail(where + ": output of a " + std::to_string(in.h) + "x" + std::to_string(in.w) +
                    " input would be empty");
      }
      if (!kernels::conv2d_is_valid(s.conv.params, conv->views())) {
        return fail(where + ": parameters not valid for the kernels");
      }
      e.tensors_[conv->out_tensor].shape = {oh, ow, s.conv.params.out_ch};
      s.conv.packed_offset = packed_total;
      s.conv.packed_size = kernels::conv2d_packed_bytes(s.conv.params, isa);
      packed_total += align_up(s.conv.packed_size);
      e.scratch_size_ =
          std::max(e.scratch_size_, kernels::conv2d_scratch_bytes(s.conv.params, isa));
      e.macs_ +=
          static_cast<std::uint64_t>(oh) * static_cast<std::uint64_t>(ow) *
          static_cast<std::uint64_t>(s.conv.params.out_ch) *
          static_cast<std::uint64_t>(s.conv.params.k_h * s.conv.params.k_w * s.conv.params.in_ch);
    } else {
      const auto& add = std::get<AddOp>(model.ops[i]);
      s.is_conv = false;
      s.add = {add.params, add.in1_tensor, add.in2_tensor, add.out_tensor};
      const TensorShape a = e.tensors_[add.in1_tensor].shape;
      const TensorShape b = e.tensors_[add.in2_tensor].shape;
      if (a.h != b.h || a.w != b.w || a.c != b.c) {
        return fail(where + ": ADD inputs have different shapes");
      }
      e.tensors_[add.out_tensor].shape = a;
    }
    e.steps_.push_back(s);
  }
  e.latent_ = model.latent_op().out_tensor;

  // Lifetimes: a tensor lives from the op that writes it (tensor 0: before op 0) to the last op
  // that reads it; the latent lives to the end.
  const std::size_t n_ops = e.steps_.size();
  std::vector<std::size_t> last_use(e.tensors_.size(), 0);
  for (std::size_t i = 0; i < n_ops; ++i) {
    const Step& s = e.steps_[i];
    if (s.is_conv) {
      last_use[s.conv.in] = i;
    } else {
      last_use[s.add.in1] = i;
      last_use[s.add.in2] = i;
    }
  }
  last_use[e.latent_] = n_ops;

  // First-fit placement in op order. An op's output never overlaps its inputs (they are live).
  std::vector<Block> live;
  std::size_t peak = 0;
  const auto place = [&](std::uint32_t t, std::size_t now) {
    const std::size_t size = align_up(e.tensors_[t].shape.elements());
    const std::size_t off = first_fit(live, size);
    e.tensors_[t].offset = off;
    live.push_back({off, size, last_use[t], t});
    peak = std::max(peak, off + size);
    (void)now;
  };
  place(0, 0);
  for (std::size_t i = 0; i < n_ops; ++i) {
    const Step& s = e.steps_[i];
    place(s.is_conv ? s.conv.out : s.add.out, i);
    if (plan == Plan::kReuse) std::erase_if(live, [i](const Block& b) { return b.last_use <= i; });
  }
  e.scratch_offset_ = peak;
  e.arena_size_ = peak + align_up(e.scratch_size_);
  e.arena_ = allocate(e.arena_size_);

  e.packed_size_ = packed_total;
  e.packed_ = allocate(packed_total);
  for (std::size_t i = 0; i < n_ops; ++i) {
    const Step& s = e.steps_[i];
    if (!s.is_conv) continue;
    const auto& conv = std::get<ConvOp>(model.ops[i]);
    kernels::conv2d_pack(s.conv.params, conv.views(), isa,
                         {e.packed_.get() + s.conv.packed_offset, s.conv.packed_size});
  }
  if (threads > 1) e.pool_.reset(new WorkerPool(threads));
  return e;
}

std::span<std::int8_t> Encoder::tensor_mut(std::uint32_t t) noexcept {
  return {static_cast<std::int8_t*>(static_cast<void*>(arena_.get() + tensors_[t].offset)),
          tensors_[t].shape.elements()};
}

std::span<const std::int8_t> Encoder::tensor(std::uint32_t t) const noexcept {
  return {
      static_cast<const std::int8_t*>(static_cast<const void*>(arena_.get() + tensors_[t].offset)),
      tensors_[t].shape.elements()};
}

std::span<const std::int8_t> Encoder::encode(std::span<const std::uint8_t> rgb) noexcept {
  if (rgb.size() != static_cast<std::size_t>(height_) * static_cast<std::size_t>(width_) * 3) {
    return {};
  }
  const TensorShape in = tensors_[0].shape;
  preprocess_rgb(rgb, height_, width_, in.h, in.w, tensor_mut(0));
  if (pool_) {
    pool_->run(&Encoder::run_steps_job, this);
    return tensor(latent_);
  }
  const std::span<std::byte> scratch{arena_.get() + scratch_offset_, scratch_size_};
  for (const Step& s : steps_) {
    if (s.is_conv) {
      kernels::conv2d(s.conv.params, isa_,
                      {packed_.get() + s.conv.packed_offset, s.conv.packed_size}, tensor(s.conv.in),
                      tensor_mut(s.conv.out), scratch);
    } else {
      kernels::add(s.add.params, isa_, tensor(s.add.in1), tensor(s.add.in2), tensor_mut(s.add.out));
    }
  }
  return tensor(latent_);
}

void Encoder::run_steps_job(void* self, std::uint32_t worker) noexcept {
  auto* e = static_cast<Encoder*>(self);
  e->run_steps(worker, e->pool_->size());
}

// One worker's part of every op. Each phase writes disjoint rows/elements; the sync() after it
// publishes them before any worker reads them (the next phase reads whole tensors).
void Encoder::run_steps(std::uint32_t w, std::uint32_t workers) noexcept {
  const std::span<std::byte> scratch{arena_.get() + scratch_offset_, scratch_size_};
  for (const Step& s : steps_) {
    if (s.is_conv) {
      const kernels::Conv2dParams& p = s.conv.params;
      const Range pad = share(kernels::conv2d_padded_rows(p), w, workers);
      kernels::conv2d_pad(p, isa_, tensor(s.conv.in), scratch, static_cast<std::int32_t>(pad.begin),
                          static_cast<std::int32_t>(pad.end));
      pool_->sync();
      const Range rows = share(kernels::conv2d_out_h(p), w, workers);
      kernels::conv2d_rows(p, isa_, {packed_.get() + s.conv.packed_offset, s.conv.packed_size},
                           scratch, tensor_mut(s.conv.out), static_cast<std::int32_t>(rows.begin),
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
    pool_->sync();
  }
}

}  // namespace edgegrasp::edge_fw::model
