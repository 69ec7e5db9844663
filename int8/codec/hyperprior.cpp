#include "edgegrasp/int8/codec/hyperprior.hpp"

#include <algorithm>
#include <string>
#include <variant>

#include "edgegrasp/int8/kernels/reference/depth_to_space.hpp"

namespace edgegrasp::int8::codec {
namespace {

std::string size_text(std::int32_t h, std::int32_t w) {
  return std::to_string(h) + "x" + std::to_string(w);
}

// h_s's upsampling factor: Π D2S blocks / Π conv strides per axis (0 if not a whole number or
// the two axes differ).
std::int32_t upsampling(const model::ModelFile& m) {
  std::int64_t up_h = 1, up_w = 1, down_h = 1, down_w = 1;
  for (const model::Op& op : m.ops) {
    if (const auto* d = std::get_if<model::DepthToSpaceOp>(&op)) {
      up_h *= d->params.block;
      up_w *= d->params.block;
    } else if (const auto* c = std::get_if<model::ConvOp>(&op)) {
      down_h *= c->params.stride_h;
      down_w *= c->params.stride_w;
    }
    if (up_h > (1 << 16) || down_h > (1 << 16) || up_w > (1 << 16) || down_w > (1 << 16)) return 0;
  }
  if (up_h % down_h != 0 || up_w % down_w != 0 || up_h / down_h != up_w / down_w) return 0;
  return static_cast<std::int32_t>(up_h / down_h);
}

}  // namespace

Result<HyperEncoder> HyperEncoder::create(const model::ModelFile& h_a, std::int32_t latent_h,
                                          std::int32_t latent_w, kernels::Isa isa,
                                          const model::RunnerOptions& options) {
  if (h_a.input_kind != model::InputKind::kInt8Tensor) {
    return Error{ErrorCode::kInvalidArgument, "hyper-encoder",
                 "the model's input is not an int8 tensor (input_kind 1)"};
  }
  auto r = model::GraphRunner::create(h_a, latent_h, latent_w, isa, options);
  if (!r) return r.error();
  return HyperEncoder(std::move(r).value(), h_a.tables);
}

Result<ScaleIndexer> ScaleIndexer::create(const model::ModelFile& h_s, std::int32_t latent_h,
                                          std::int32_t latent_w, kernels::Isa isa,
                                          const model::RunnerOptions& options) {
  const auto refuse = [](std::string why) {
    return Error{ErrorCode::kInvalidArgument, "scale indexer", std::move(why)};
  };
  if (h_s.input_kind != model::InputKind::kInt8Tensor) {
    return refuse("the model's input is not an int8 tensor (input_kind 1)");
  }
  const std::int32_t up = upsampling(h_s);
  if (up < 1) return refuse("the model does not upsample both axes by one whole factor");
  const std::size_t n = h_s.ops.size();
  const auto* last = std::get_if<model::ConvOp>(&h_s.ops[n - 1]);
  const auto* d2s = n >= 3 ? std::get_if<model::DepthToSpaceOp>(&h_s.ops[n - 2]) : nullptr;
  const auto* before = n >= 3 ? std::get_if<model::ConvOp>(&h_s.ops[n - 3]) : nullptr;
  if (last == nullptr || d2s == nullptr || before == nullptr ||
      d2s->in_tensor != before->out_tensor || last->in_tensor != d2s->out_tensor) {
    return refuse("the model's last ops are not CONV -> D2S -> CONV");
  }
  if (latent_h < 1 || latent_w < 1 || latent_h > 8192 || latent_w > 8192) {
    return refuse("latent " + size_text(latent_h, latent_w) + " outside 1..8192");
  }
  // The head: h_s without its last two ops (its output is the conv before the D2S).
  model::ModelFile head_model = h_s;
  head_model.ops.resize(n - 2);
  auto head = model::GraphRunner::create(head_model, (latent_h + up - 1) / up,
                                         (latent_w + up - 1) / up, isa, options);
  if (!head) return head.error();
  kernels::DepthToSpaceParams p = d2s->params;
  p.in_h = head->latent_shape().h;
  p.in_w = head->latent_shape().w;
  if (p.in_h * p.block < latent_h || p.in_w * p.block < latent_w) {
    return Error{ErrorCode::kUnsupportedShape, "scale indexer",
                 "the model's grid " + size_text(p.in_h * p.block, p.in_w * p.block) +
                     " is smaller than the latent " + size_text(latent_h, latent_w)};
  }
  // The tail: the last conv alone, its input the cropped grid (an int8 tensor with the D2S's
  // quantization).
  model::ModelFile tail_model;
  tail_model.input_kind = model::InputKind::kInt8Tensor;
  tail_model.pad_rule = model::PadRule::kNone;
  tail_model.downsample = 1;
  tail_model.in_channels = static_cast<std::uint16_t>(h_s.tensors[d2s->out_tensor].channels);
  tail_model.tensors = {h_s.tensors[d2s->out_tensor], h_s.tensors[last->out_tensor]};
  model::ConvOp conv = *last;
  conv.in_tensor = 0;
  conv.out_tensor = 1;
  tail_model.ops.emplace_back(std::move(conv));
  auto tail = model::GraphRunner::create(tail_model, latent_h, latent_w, isa, options);
  if (!tail) return tail.error();
  if (tail->latent_shape().h != latent_h || tail->latent_shape().w != latent_w) {
    return Error{ErrorCode::kUnsupportedShape, "scale indexer",
                 "the last conv's output is " +
                     size_text(tail->latent_shape().h, tail->latent_shape().w) +
                     ", not the latent's " + size_text(latent_h, latent_w)};
  }
  ScaleIndexer s(std::move(head).value(), std::move(tail).value());
  s.d2s_ = p;
  s.grid_tensor_ = d2s->out_tensor;
  s.v_tensor_ = last->out_tensor;
  s.grid_.resize(kernels::depth_to_space_elements(p));
  s.latent_h_ = latent_h;
  s.latent_w_ = latent_w;
  s.cropped_.resize(static_cast<std::size_t>(latent_h) * static_cast<std::size_t>(latent_w) *
                    static_cast<std::size_t>(p.out_ch));
  s.index_.resize(s.tail_.latent_shape().elements());
  return s;
}

Result<std::span<const std::uint8_t>> ScaleIndexer::run(std::span<const std::int8_t> z_hat) {
  const auto before = head_.run_tensor(z_hat);
  if (!before) return before.error();
  kernels::reference::depth_to_space(d2s_, *before, grid_);
  // Rows 0 … latent_h − 1, and of each the first latent_w pixels (all channels: contiguous).
  const std::size_t row =
      static_cast<std::size_t>(latent_w_) * static_cast<std::size_t>(d2s_.out_ch);
  const std::size_t grid_row =
      static_cast<std::size_t>(d2s_.in_w * d2s_.block) * static_cast<std::size_t>(d2s_.out_ch);
  for (std::size_t y = 0; y < static_cast<std::size_t>(latent_h_); ++y) {
    std::copy_n(grid_.begin() + static_cast<std::ptrdiff_t>(y * grid_row), row,
                cropped_.begin() + static_cast<std::ptrdiff_t>(y * row));
  }
  const auto v = tail_.run_tensor(cropped_);
  if (!v) return v.error();
  for (std::size_t i = 0; i < v->size(); ++i) index_[i] = scale_index((*v)[i]);
  return std::span<const std::uint8_t>(index_);
}

std::span<const std::int8_t> ScaleIndexer::tensor(std::uint32_t t) const noexcept {
  if (t == grid_tensor_) return grid_;
  if (t == v_tensor_) return codes();
  return head_.tensor(t);
}

}  // namespace edgegrasp::int8::codec
