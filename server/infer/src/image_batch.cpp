#include "edgegrasp/server/infer/image_batch.hpp"

#include <cstring>
#include <stdexcept>

namespace edgegrasp::server::infer {
namespace {

// The views are tensor's images 0..N-1 in order, none cropped.
bool is_whole_tensor(std::span<const ImageView> views) {
  const Tensor* t = views.front().tensor;
  if (static_cast<std::int64_t>(views.size()) != t->shape[0]) return false;
  for (std::size_t k = 0; k < views.size(); ++k) {
    const auto& v = views[k];
    if (v.tensor != t || v.index != static_cast<std::int64_t>(k) || !v.whole_image()) return false;
  }
  return true;
}

}  // namespace

bool ImageView::whole_image() const {
  return height == tensor->shape[2] && width == tensor->shape[3];
}

ImageBatch::ImageBatch(std::span<const ImageView> views) {
  if (views.empty()) throw std::invalid_argument("ImageBatch: no images");
  if (is_whole_tensor(views)) {
    whole_ = views.front().tensor;
    return;
  }
  const std::int64_t channels = views.front().tensor->shape[1];
  const std::int64_t out_h = views.front().height;
  const std::int64_t out_w = views.front().width;
  gathered_ = Tensor({static_cast<std::int64_t>(views.size()), channels, out_h, out_w});
  const auto row_bytes = static_cast<std::size_t>(out_w) * sizeof(float);
  float* dst = gathered_.data.data();
  for (const auto& v : views) {
    if (v.height != out_h || v.width != out_w || v.tensor->shape[1] != channels) {
      throw std::invalid_argument("ImageBatch: images of different sizes");
    }
    const std::int64_t in_h = v.tensor->shape[2];
    const std::int64_t in_w = v.tensor->shape[3];
    for (std::int64_t c = 0; c < channels; ++c) {
      for (std::int64_t y = 0; y < out_h; ++y) {
        const auto src = static_cast<std::size_t>(((v.index * channels + c) * in_h + y) * in_w);
        std::memcpy(dst, v.tensor->data.data() + src, row_bytes);
        dst += out_w;
      }
    }
  }
}

}  // namespace edgegrasp::server::infer
