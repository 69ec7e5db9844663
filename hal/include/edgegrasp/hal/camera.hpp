#pragma once
// A camera that delivers packed 8-bit RGB frames into caller-owned buffers.
#include <cstddef>
#include <cstdint>
#include <span>

#include "edgegrasp/hal/clock.hpp"

namespace edgegrasp::hal {

/// Return convention of every Camera call.
enum class CameraResult : uint8_t {
  kOk,              ///< a frame was written
  kBufferTooSmall,  ///< the buffer is smaller than frame_bytes(); nothing written
  kTimeout,         ///< no frame within the backend's timeout; try again
  kEndOfStream,     ///< a finite source (file sequence without looping) is exhausted
  kFormatError,     ///< the source delivered data that cannot be decoded; the frame is skipped
  kIoError,         ///< the device or file failed; the camera must be reopened
};

struct CameraFormat {
  uint32_t width = 0;
  uint32_t height = 0;
  /// Packed RGB, 3 bytes a pixel, rows without padding.
  std::size_t frame_bytes() const { return std::size_t{width} * height * 3U; }
};

struct FrameInfo {
  uint32_t width = 0;
  uint32_t height = 0;
  uint64_t sequence = 0;  ///< counts delivered frames from 0; gaps mean the backend dropped frames
  TimePoint timestamp{};  ///< capture time in the monotonic domain
};

class Camera {
 public:
  virtual ~Camera() = default;
  /// The size every capture() delivers; fixed for the camera's lifetime.
  virtual CameraFormat format() const = 0;
  /// Writes the next frame as packed RGB into `rgb` (at least format().frame_bytes()).
  virtual CameraResult capture(std::span<uint8_t> rgb, FrameInfo& info) = 0;
};

}  // namespace edgegrasp::hal
