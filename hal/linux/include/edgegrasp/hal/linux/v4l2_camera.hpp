#pragma once
// Camera on a V4L2 capture device: mmap streaming with a small ring of driver buffers, YUYV or
// MJPEG converted to packed RGB into the caller's buffer.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "edgegrasp/hal/camera.hpp"
#include "edgegrasp/hal/clock.hpp"
#include "edgegrasp/hal/linux/mjpeg_decoder.hpp"

namespace edgegrasp::hal::linuxhal {

struct V4l2Options {
  uint32_t width = 640;  ///< requested; the driver may pick the nearest size it supports
  uint32_t height = 480;
  uint32_t buffers = 4;       ///< mmap ring size (2..16)
  int timeout_ms = 1000;      ///< capture() waits this long for a frame, then returns kTimeout
  bool prefer_mjpeg = false;  ///< take MJPEG over YUYV when the device offers both
};

class V4l2Camera final : public Camera {
 public:
  enum class PixelFormat : uint8_t { kYuyv, kMjpeg };

  /// Opens and starts streaming. nullptr with `error` set when the device is missing, cannot
  /// stream, or offers neither YUYV nor (when built with libturbojpeg) MJPEG.
  static std::unique_ptr<V4l2Camera> open(const std::string& device, const V4l2Options& options,
                                          const Clock& clock, std::string& error);
  ~V4l2Camera() override;
  V4l2Camera(const V4l2Camera&) = delete;
  V4l2Camera& operator=(const V4l2Camera&) = delete;

  CameraFormat format() const override { return format_; }
  CameraResult capture(std::span<uint8_t> rgb, FrameInfo& info) override;
  PixelFormat pixel_format() const { return pixel_format_; }
  const std::string& last_error() const { return last_error_; }
  const std::string& driver_name() const { return driver_; }

 private:
  struct Mapping {
    void* data = nullptr;
    std::size_t length = 0;
  };
  V4l2Camera(int fd, const Clock& clock) : fd_(fd), clock_(clock) {}

  int fd_;
  const Clock& clock_;
  CameraFormat format_;
  PixelFormat pixel_format_ = PixelFormat::kYuyv;
  std::size_t stride_ = 0;
  int timeout_ms_ = 1000;
  bool streaming_ = false;
  std::vector<Mapping> buffers_;
  MjpegDecoder mjpeg_;
  std::string driver_;
  std::string last_error_;
};

}  // namespace edgegrasp::hal::linuxhal
