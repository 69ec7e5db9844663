#include "edgegrasp/server/infer/frame_input.hpp"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <turbojpeg.h>

#include <cstring>
#include <stdexcept>

#include "edgegrasp/entropy/rans_decoder.hpp"

namespace edgegrasp::server::infer {
namespace {

using protocol::ErrorCode;

// uint8 RGB interleaved (HWC) -> float NCHW / 255.
Tensor planar_from_rgb(const std::uint8_t* rgb, std::int64_t h, std::int64_t w) {
  Tensor t({1, 3, h, w});
  const auto plane = static_cast<std::size_t>(h * w);
  for (std::size_t i = 0; i < plane; ++i) {
    for (std::size_t c = 0; c < 3; ++c) {
      t.data[c * plane + i] = static_cast<float>(rgb[3 * i + c]) * (1.0f / 255.0f);
    }
  }
  return t;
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

Tensor latent_symbols(const protocol::Frame& frame, const CodecModel& model) {
  if (frame.channels != model.latent_channels) {
    throw FrameError(ErrorCode::kBadField, "latent channels " + std::to_string(frame.channels) +
                                               " != the model's " +
                                               std::to_string(model.latent_channels));
  }
  // The shape is the model's for this image size, exactly (the encoder pads to a multiple of
  // the downsampling, models/FORMAT.md), and checked before anything is allocated: a FRAME that
  // declares a huge latent for a small image is refused here, not by the allocator.
  check_image_size(frame);
  const std::size_t f = model.downsample;
  const std::size_t want_h = (std::size_t{frame.image_height} + f - 1) / f;
  const std::size_t want_w = (std::size_t{frame.image_width} + f - 1) / f;
  if (frame.height != want_h || frame.width != want_w) {
    throw FrameError(ErrorCode::kBadField, "latent is " + std::to_string(frame.height) + "x" +
                                               std::to_string(frame.width) + ", the model makes " +
                                               std::to_string(want_h) + "x" +
                                               std::to_string(want_w) + " for a " +
                                               std::to_string(frame.image_height) + "x" +
                                               std::to_string(frame.image_width) + " image");
  }
  const std::size_t c = frame.channels, h = frame.height, w = frame.width;
  std::vector<std::int8_t> symbols(c * h * w);
  const auto result = entropy::rans_decode(frame.data, model.tables, symbols);
  if (result.error != entropy::Error::kOk) {
    throw FrameError(ErrorCode::kBadField,
                     "latent bitstream refused: " + std::string(entropy::to_string(result.error)));
  }
  Tensor t({1, static_cast<std::int64_t>(c), static_cast<std::int64_t>(h),
            static_cast<std::int64_t>(w)});
  for (std::size_t y = 0; y < h; ++y) {
    for (std::size_t x = 0; x < w; ++x) {
      for (std::size_t ch = 0; ch < c; ++ch) {
        t.data[(ch * h + y) * w + x] = static_cast<float>(symbols[(y * w + x) * c + ch]);
      }
    }
  }
  return t;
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

Tensor crop_image(const Tensor& batch, std::int64_t index, std::int64_t h, std::int64_t w) {
  const auto channels = batch.shape[1], H = batch.shape[2], W = batch.shape[3];
  Tensor t({1, channels, h, w});
  for (std::int64_t c = 0; c < channels; ++c) {
    for (std::int64_t y = 0; y < h; ++y) {
      const auto src = static_cast<std::size_t>(((index * channels + c) * H + y) * W);
      const auto dst = static_cast<std::size_t>((c * h + y) * w);
      std::memcpy(&t.data[dst], &batch.data[src], static_cast<std::size_t>(w) * sizeof(float));
    }
  }
  return t;
}

Tensor stack(const std::vector<const Tensor*>& parts) {
  auto shape = parts.front()->shape;
  shape[0] = static_cast<std::int64_t>(parts.size());
  Tensor t;
  t.shape = shape;
  t.data.reserve(parts.size() * parts.front()->size());
  for (const auto* p : parts) t.data.insert(t.data.end(), p->data.begin(), p->data.end());
  return t;
}

}  // namespace edgegrasp::server::infer
