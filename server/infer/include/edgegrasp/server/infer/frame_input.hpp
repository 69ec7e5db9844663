#pragma once
// RAW and JPEG FRAMEs -> the detector's image tensors (SPEC.md §5.3), and the error a frame the
// server cannot use raises. LATENT frames go through latent_decoder.hpp.
#include <cstddef>
#include <stdexcept>
#include <string>

#include "edgegrasp/protocol/error_code.hpp"
#include "edgegrasp/protocol/messages.hpp"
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

// RAW / JPEG: float32 RGB NCHW [1, 3, H, W] in [0, 1]. Throws FrameError(bad_field) for a size
// mismatch, an undecodable JPEG, or a JPEG whose header declares another size than the FRAME
// (checked before decoding).
Tensor raw_image(const protocol::Frame& frame);
Tensor jpeg_image(const protocol::Frame& frame);

}  // namespace edgegrasp::server::infer
