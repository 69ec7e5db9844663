#pragma once
// Images on their way to the detector without being copied twice: a view names one image of a
// planar batch, cropped; a batch of views becomes the detector's input tensor with one copy, or
// none when the views already are a whole tensor.
#include <cstdint>
#include <span>

#include "edgegrasp/server/infer/tensor.hpp"

namespace edgegrasp::server::infer {

// Image `index` of `tensor` ([N, 3, H, W] float32), its top-left `height` x `width` pixels
// (height <= H, width <= W). Does not own: `tensor` must outlive the view.
struct ImageView {
  const Tensor* tensor = nullptr;
  std::int64_t index = 0;
  std::int64_t height = 0, width = 0;

  // True when the view is all of image `index`: no crop.
  [[nodiscard]] bool whole_image() const;
};

// The detector's input [n, 3, h, w] for `views`, all of one size h x w. When the views are
// exactly the images of one tensor, in order, uncropped, that tensor is used as it is; otherwise
// the views are gathered (cropped) into one new tensor: one copy of each pixel.
class ImageBatch {
 public:
  explicit ImageBatch(std::span<const ImageView> views);
  ImageBatch(const ImageBatch&) = delete;
  ImageBatch& operator=(const ImageBatch&) = delete;

  [[nodiscard]] const Tensor& tensor() const { return whole_ != nullptr ? *whole_ : gathered_; }
  [[nodiscard]] bool copied() const { return whole_ == nullptr; }

 private:
  const Tensor* whole_ = nullptr;
  Tensor gathered_;
};

}  // namespace edgegrasp::server::infer
