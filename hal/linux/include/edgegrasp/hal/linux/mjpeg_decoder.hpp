#pragma once
// MJPEG frame decoding with libjpeg-turbo (TurboJPEG API). Built only when libturbojpeg is found
// (EDGEGRASP_HAL_HAVE_MJPEG); cross builds without it capture YUYV only.
#include <cstdint>
#include <span>
#include <string>

namespace edgegrasp::hal::linuxhal {

class MjpegDecoder {
 public:
  MjpegDecoder();
  ~MjpegDecoder();
  MjpegDecoder(const MjpegDecoder&) = delete;
  MjpegDecoder& operator=(const MjpegDecoder&) = delete;

  /// True when this build can decode MJPEG at all.
  static bool available();
  /// Decodes one JPEG image of exactly width x height into packed RGB. False with `error` set on
  /// corrupt data or a size mismatch; `rgb` may then hold a partial image.
  bool decode(std::span<const uint8_t> jpeg, uint32_t width, uint32_t height,
              std::span<uint8_t> rgb, std::string& error);

 private:
  void* handle_ = nullptr;
};

}  // namespace edgegrasp::hal::linuxhal
