#include "edgegrasp/hal/linux/mjpeg_decoder.hpp"

#ifdef EDGEGRASP_HAL_HAVE_MJPEG
#include <turbojpeg.h>
#endif

namespace edgegrasp::hal::linuxhal {

#ifdef EDGEGRASP_HAL_HAVE_MJPEG

MjpegDecoder::MjpegDecoder() : handle_(tjInitDecompress()) {}
MjpegDecoder::~MjpegDecoder() {
  if (handle_ != nullptr) tjDestroy(static_cast<tjhandle>(handle_));
}
bool MjpegDecoder::available() {
  return true;
}

bool MjpegDecoder::decode(std::span<const uint8_t> jpeg, uint32_t width, uint32_t height,
                          std::span<uint8_t> rgb, std::string& error) {
  if (handle_ == nullptr) {
    error = "tjInitDecompress failed";
    return false;
  }
  if (rgb.size() < std::size_t{width} * height * 3) {
    error = "RGB buffer too small";
    return false;
  }
  int w = 0;
  int h = 0;
  int subsamp = 0;
  int colorspace = 0;
  auto* tj = static_cast<tjhandle>(handle_);
  if (tjDecompressHeader3(tj, jpeg.data(), static_cast<unsigned long>(jpeg.size()), &w, &h,
                          &subsamp, &colorspace) != 0) {
    error = std::string("JPEG header: ") + tjGetErrorStr2(tj);
    return false;
  }
  if (w != static_cast<int>(width) || h != static_cast<int>(height)) {
    error = "JPEG is " + std::to_string(w) + "x" + std::to_string(h) + ", expected " +
            std::to_string(width) + "x" + std::to_string(height);
    return false;
  }
  if (tjDecompress2(tj, jpeg.data(), static_cast<unsigned long>(jpeg.size()), rgb.data(), w, 0, h,
                    TJPF_RGB, TJFLAG_FASTDCT) != 0) {
    // Warnings (e.g. "premature end of data") still leave a usable image; errors do not.
    if (tjGetErrorCode(tj) == TJERR_FATAL) {
      error = std::string("JPEG decode: ") + tjGetErrorStr2(tj);
      return false;
    }
  }
  return true;
}

#else

MjpegDecoder::MjpegDecoder() = default;
MjpegDecoder::~MjpegDecoder() = default;
bool MjpegDecoder::available() {
  return false;
}
bool MjpegDecoder::decode(std::span<const uint8_t>, uint32_t, uint32_t, std::span<uint8_t>,
                          std::string& error) {
  error = "built without libturbojpeg: MJPEG unsupported";
  return false;
}

#endif

}  // namespace edgegrasp::hal::linuxhal
