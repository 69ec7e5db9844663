#pragma once
// Turns a FRAME's payload into the tensors the graphs take (SPEC.md §5.3, FORMAT.md §2).
#include <cstddef>
#include <stdexcept>
#include <string>

#include "edgegrasp/protocol/error_code.hpp"
#include "edgegrasp/protocol/messages.hpp"
#include "edgegrasp/server/infer/codec_model.hpp"
#include "edgegrasp/server/infer/tensor.hpp"

namespace edgegrasp::server::infer {

// A frame the server cannot use; `code` goes into the ERROR sent to the robot.
class FrameError : public std::runtime_error {
 public:
  FrameError(protocol::ErrorCode code, const std::string& what)
      : std::runtime_error(what), code_(code) {}
  [[nodiscard]] protocol::ErrorCode code() const { return code_; }

 private:
  protocol::ErrorCode code_;
};

// The largest image a FRAME may describe (4K UHD): every input is bounded before allocation.
inline constexpr std::size_t kMaxImagePixels = std::size_t{3840} * 2160;
// Throws FrameError(bad_field) for an image above kMaxImagePixels.
void check_image_size(const protocol::Frame& frame);

// LATENT: rANS-decodes C·h·w symbols (NHWC raster order) into float32 NCHW [1, C, h, w].
// Throws FrameError(bad_field), before allocating, unless C is the model's channel count and
// h x w is exactly ceil(image_height / f) x ceil(image_width / f); also for a corrupt stream.
Tensor latent_symbols(const protocol::Frame& frame, const CodecModel& model);

// RAW / JPEG: float32 RGB NCHW [1, 3, H, W] in [0, 1]. Throws FrameError(bad_field) for a size
// mismatch, an undecodable JPEG, or a JPEG whose header declares another size than the FRAME
// (checked before decoding).
Tensor raw_image(const protocol::Frame& frame);
Tensor jpeg_image(const protocol::Frame& frame);

// Image `index` of a [N, 3, H', W'] batch, cropped to [1, 3, h, w] (h ≤ H', w ≤ W').
Tensor crop_image(const Tensor& batch, std::int64_t index, std::int64_t h, std::int64_t w);

// Stacks [1, ...] tensors of equal shape into [N, ...].
Tensor stack(const std::vector<const Tensor*>& parts);

}  // namespace edgegrasp::server::infer
