#include "edgegrasp/edge_fw/codec/hyperprior.hpp"

#include <string>
#include <variant>

namespace edgegrasp::edge_fw::codec {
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
  if (h_s.input_kind != model::InputKind::kInt8Tensor) {
    return Error{ErrorCode::kInvalidArgument, "scale indexer",
                 "the model's input is not an int8 tensor (input_kind 1)"};
  }
  const std::int32_t up = upsampling(h_s);
  if (up < 1) {
    return Error{ErrorCode::kInvalidArgument, "scale indexer",
                 "the model does not upsample both axes by one whole factor"};
  }
  if (latent_h < 1 || latent_w < 1 || latent_h % up != 0 || latent_w % up != 0) {
    return Error{ErrorCode::kUnsupportedShape, "scale indexer",
                 "latent " + size_text(latent_h, latent_w) + " is not a multiple of " +
                     std::to_string(up) + " on both sides (no crop op in the model file yet)"};
  }
  auto r = model::GraphRunner::create(h_s, latent_h / up, latent_w / up, isa, options);
  if (!r) return r.error();
  const model::TensorShape v = r->latent_shape();
  if (v.h != latent_h || v.w != latent_w) {
    return Error{ErrorCode::kUnsupportedShape, "scale indexer",
                 "the model's output is " + size_text(v.h, v.w) + ", not the latent's " +
                     size_text(latent_h, latent_w)};
  }
  const std::uint32_t v_tensor = h_s.latent_op().out_tensor;
  return ScaleIndexer(std::move(r).value(), v_tensor, v.elements());
}

Result<std::span<const std::uint8_t>> ScaleIndexer::run(std::span<const std::int8_t> z_hat) {
  const auto v = runner_.run_tensor(z_hat);
  if (!v) return v.error();
  for (std::size_t i = 0; i < v->size(); ++i) index_[i] = scale_index((*v)[i]);
  return std::span<const std::uint8_t>(index_);
}

}  // namespace edgegrasp::edge_fw::codec
