#include "edgegrasp/server/infer/frame_input.hpp"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <turbojpeg.h>

#include <cstring>
#include <stdexcept>

#include "edgegrasp/detect/image_tensor.hpp"

namespace edgegrasp::server::infer {
namespace {

using protocol::ErrorCode;

// uint8 RGB interleaved (HWC) -> float NCHW / 255: detect's one conversion (image_tensor.hpp).
Tensor planar_from_rgb(const std::uint8_t* rgb, std::int64_t h, std::int64_t w) {
  return detect::image_tensor(
      std::span<const std::uint8_t>(rgb, static_cast<std::size_t>(h * w * 3)), h, w);
}

}  // namespace

void check_image_size(const protocol::Frame& frame) {
  const std::size_t pixels = std::size_t{frame.image_height} * frame.image_width;
  if (pixels > kMaxImagePixels) {
    throw FrameError(ErrorCode::kBadField, "image " + std::to_string(frame.image_width) + "x" +
                                               std::to_string(frame.image_height) +
                                               " is larger than this server's " +
                                               std::to_string(kMaxImagePixels) + " pixels");
  }
}

Tensor raw_image(const protocol::Frame& frame) {
  check_image_size(frame);
  const std::size_t h = frame.image_height, w = frame.image_width;
  if (frame.channels != 3 || frame.height != h || frame.width != w ||
      frame.data.size() != 3 * h * w) {
    throw FrameError(ErrorCode::kBadField, "RAW frame is not 3 x image_height x image_width bytes");
  }
  return planar_from_rgb(frame.data.data(), static_cast<std::int64_t>(h),
                         static_cast<std::int64_t>(w));
}

Tensor jpeg_image(const protocol::Frame& frame) {
  check_image_size(frame);
  // The JPEG's own header, read before decoding: its declared size must be the FRAME's, so a
  // small file that declares a huge image (a decompression bomb) is never decoded.
  int jw = 0, jh = 0, subsampling = 0, colourspace = 0;
  tjhandle header = tjInitDecompress();
  if (header == nullptr) throw std::runtime_error("libturbojpeg: cannot create a decompressor");
  const int rc =
      tjDecompressHeader3(header, frame.data.data(), static_cast<unsigned long>(frame.data.size()),
                          &jw, &jh, &subsampling, &colourspace);
  tjDestroy(header);
  if (rc != 0) throw FrameError(ErrorCode::kBadField, "JPEG header cannot be read");
  if (jh != frame.image_height || jw != frame.image_width) {
    throw FrameError(ErrorCode::kBadField, "JPEG declares " + std::to_string(jw) + "x" +
                                               std::to_string(jh) + ", FRAME says " +
                                               std::to_string(frame.image_width) + "x" +
                                               std::to_string(frame.image_height));
  }
  cv::Mat bgr;
  try {
    bgr = cv::imdecode(cv::Mat(1, static_cast<int>(frame.data.size()), CV_8UC1,
                               const_cast<std::uint8_t*>(frame.data.data())),
                       cv::IMREAD_COLOR);
  } catch (const cv::Exception& e) {
    throw FrameError(ErrorCode::kBadField, std::string("JPEG refused: ") + e.what());
  }
  if (bgr.empty()) throw FrameError(ErrorCode::kBadField, "JPEG could not be decoded");
  if (bgr.rows != frame.image_height || bgr.cols != frame.image_width) {
    throw FrameError(ErrorCode::kBadField, "JPEG is " + std::to_string(bgr.cols) + "x" +
                                               std::to_string(bgr.rows) + ", FRAME says " +
                                               std::to_string(frame.image_width) + "x" +
                                               std::to_string(frame.image_height));
  }
  cv::Mat rgb;
  cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
  return planar_from_rgb(rgb.ptr<std::uint8_t>(), rgb.rows, rgb.cols);
}

}  // namespace edgegrasp::server::infer
