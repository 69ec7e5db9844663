#include "edgegrasp/edge_fw/app/frame_encoder.hpp"

#include <algorithm>
#include <vector>

#include "edgegrasp/edge_fw/codec/latent_coder.hpp"
#include "edgegrasp/edge_fw/codec/latent_encoder_v2.hpp"
#include "edgegrasp/edge_fw/codec/latent_frame.hpp"
#include "edgegrasp/int8/kernels/conv2d.hpp"

#if EDGEGRASP_EDGE_APP_HAVE_JPEG
#include <turbojpeg.h>
#endif

namespace edgegrasp::edge_fw::app {

namespace {

std::size_t rgb_bytes(std::int32_t h, std::int32_t w) {
  return static_cast<std::size_t>(h) * static_cast<std::size_t>(w) * 3U;
}

// The FRAME fields every image scheme shares (SPEC §5.3: channels 3, the image's size, 1/255).
void image_frame_fields(protocol::Frame& f, protocol::Scheme scheme, std::int32_t h, std::int32_t w,
                        std::uint64_t capture_us) {
  f.capture_us = capture_us;
  f.scheme = scheme;
  f.channels = 3;
  f.height = f.image_height = static_cast<std::uint16_t>(h);
  f.width = f.image_width = static_cast<std::uint16_t>(w);
  f.scale = 1.0F / 255.0F;
  f.zero_point = 0;
}

// The refusal int8::model::Encoder::run gives a LATENT frame of the wrong size, for the other
// schemes.
Result<void> check_size(std::span<const std::uint8_t> rgb, std::int32_t h, std::int32_t w) {
  if (rgb.size() == rgb_bytes(h, w)) return {};
  return Error{ErrorCode::kInvalidArgument, "input",
               "image of " + std::to_string(rgb.size()) + " bytes, expected " + std::to_string(h) +
                   "x" + std::to_string(w) + "x3"};
}

class LatentEncoder final : public FrameEncoder {
 public:
  LatentEncoder(const int8::model::ModelFile& model, int8::model::Encoder encoder, std::string name)
      : model_(model),
        encoder_(std::move(encoder)),
        name_(std::move(name)),
        stream_(codec::max_bitstream_bytes(encoder_.latent_shape().elements())) {}

  protocol::Scheme scheme() const override { return protocol::Scheme::kLatent; }
  const std::string& name() const override { return name_; }

  Result<void> encode(std::span<const std::uint8_t> rgb, std::uint64_t capture_us,
                      protocol::Frame& out) override {
    const auto latent = encoder_.run(rgb);
    if (!latent) return latent.error();  // "input: image of N bytes, expected HxWx3"
    const auto coded = codec::encode_latent(*latent, model_.tables, stream_);
    if (coded.error != entropy::Error::kOk) {
      return Error{ErrorCode::kCodingFailed, name_,
                   "rANS coding failed: " + std::string(entropy::to_string(coded.error))};
    }
    auto data = std::move(out.data);  // keep the caller's capacity
    out = codec::latent_frame(model_, encoder_.latent_shape(), encoder_.input_height(),
                              encoder_.input_width(), {}, capture_us);
    data.assign(stream_.begin(), stream_.begin() + static_cast<std::ptrdiff_t>(coded.bytes));
    out.data = std::move(data);
    return {};
  }

 private:
  const int8::model::ModelFile& model_;
  int8::model::Encoder encoder_;
  std::string name_;
  std::vector<std::uint8_t> stream_;
};

// Codec v2: the same FRAME, its data the v2 stream.
class LatentV2FrameEncoder final : public FrameEncoder {
 public:
  LatentV2FrameEncoder(const int8::codec::CodecBundle& bundle, codec::LatentEncoderV2 encoder,
                       std::string name)
      : bundle_(bundle), encoder_(std::move(encoder)), name_(std::move(name)) {}

  protocol::Scheme scheme() const override { return protocol::Scheme::kLatent; }
  const std::string& name() const override { return name_; }

  Result<void> encode(std::span<const std::uint8_t> rgb, std::uint64_t capture_us,
                      protocol::Frame& out) override {
    const auto coded = encoder_.encode(rgb);
    if (!coded) {
      if (coded.error().code != ErrorCode::kCodingFailed) return coded.error();
      return Error{ErrorCode::kCodingFailed, name_, coded.error().message};
    }
    auto data = std::move(out.data);  // keep the caller's capacity
    out = codec::latent_frame(bundle_.encoder, encoder_.latent_shape(),
                              encoder_.encoder().input_height(), encoder_.encoder().input_width(),
                              {}, capture_us);
    data.assign(coded->begin(), coded->end());
    out.data = std::move(data);
    return {};
  }

 private:
  const int8::codec::CodecBundle& bundle_;
  codec::LatentEncoderV2 encoder_;
  std::string name_;
};

class RawEncoder final : public FrameEncoder {
 public:
  RawEncoder(std::int32_t h, std::int32_t w) : h_(h), w_(w) {}
  protocol::Scheme scheme() const override { return protocol::Scheme::kRaw; }
  const std::string& name() const override { return name_; }
  Result<void> encode(std::span<const std::uint8_t> rgb, std::uint64_t capture_us,
                      protocol::Frame& out) override {
    if (auto size = check_size(rgb, h_, w_); !size) return size;
    image_frame_fields(out, protocol::Scheme::kRaw, h_, w_, capture_us);
    out.data.assign(rgb.begin(), rgb.end());
    return {};
  }

 private:
  std::int32_t h_, w_;
  std::string name_ = "raw";
};

#if EDGEGRASP_EDGE_APP_HAVE_JPEG
class JpegEncoder final : public FrameEncoder {
 public:
  JpegEncoder(std::int32_t h, std::int32_t w, int quality, tjhandle handle)
      : h_(h),
        w_(w),
        quality_(quality),
        handle_(handle),
        name_("jpeg:q" + std::to_string(quality)) {
    // tjBufSize is the worst case, so tjCompress2 never reallocates (TJFLAG_NOREALLOC).
    buffer_.resize(tjBufSize(w, h, TJSAMP_420));
  }
  ~JpegEncoder() override { tjDestroy(handle_); }
  JpegEncoder(const JpegEncoder&) = delete;
  JpegEncoder& operator=(const JpegEncoder&) = delete;

  protocol::Scheme scheme() const override { return protocol::Scheme::kJpeg; }
  const std::string& name() const override { return name_; }
  Result<void> encode(std::span<const std::uint8_t> rgb, std::uint64_t capture_us,
                      protocol::Frame& out) override {
    if (auto size = check_size(rgb, h_, w_); !size) return size;
    unsigned char* dst = buffer_.data();
    unsigned long size = buffer_.size();
    if (tjCompress2(handle_, rgb.data(), w_, 0, h_, TJPF_RGB, &dst, &size, TJSAMP_420, quality_,
                    TJFLAG_NOREALLOC | TJFLAG_FASTDCT) != 0) {
      return Error{ErrorCode::kCodingFailed, name_,
                   std::string("JPEG compression failed: ") + tjGetErrorStr2(handle_)};
    }
    image_frame_fields(out, protocol::Scheme::kJpeg, h_, w_, capture_us);
    out.data.assign(buffer_.begin(), buffer_.begin() + static_cast<std::ptrdiff_t>(size));
    return {};
  }

 private:
  std::int32_t h_, w_;
  int quality_;
  tjhandle handle_;
  std::string name_;
  std::vector<unsigned char> buffer_;
};
#endif

}  // namespace

Result<std::unique_ptr<FrameEncoder>> make_latent_encoder(const int8::model::ModelFile& model,
                                                          std::string name, std::int32_t height,
                                                          std::int32_t width,
                                                          std::uint32_t threads) {
  auto encoder = int8::model::Encoder::create(model, height, width, int8::kernels::best_isa(),
                                              {.threads = threads});
  if (!encoder) return encoder.error();
  return std::unique_ptr<FrameEncoder>(
      std::make_unique<LatentEncoder>(model, std::move(*encoder), std::move(name)));
}

Result<std::unique_ptr<FrameEncoder>> make_latent_encoder_v2(const int8::codec::CodecBundle& bundle,
                                                             std::string name, std::int32_t height,
                                                             std::int32_t width,
                                                             std::uint32_t threads) {
  auto encoder = codec::LatentEncoderV2::create(bundle, height, width, int8::kernels::best_isa(),
                                                {.threads = threads});
  if (!encoder) return encoder.error();
  return std::unique_ptr<FrameEncoder>(
      std::make_unique<LatentV2FrameEncoder>(bundle, std::move(*encoder), std::move(name)));
}

std::unique_ptr<FrameEncoder> make_raw_encoder(std::int32_t height, std::int32_t width) {
  return std::make_unique<RawEncoder>(height, width);
}

bool have_jpeg() noexcept {
  return EDGEGRASP_EDGE_APP_HAVE_JPEG != 0;
}

Result<std::unique_ptr<FrameEncoder>> make_jpeg_encoder(std::int32_t height, std::int32_t width,
                                                        int quality) {
#if EDGEGRASP_EDGE_APP_HAVE_JPEG
  if (quality < 1 || quality > 100) {
    return Error{ErrorCode::kInvalidArgument, "",
                 "JPEG quality " + std::to_string(quality) + " is not in 1..100"};
  }
  tjhandle handle = tjInitCompress();
  if (handle == nullptr) {
    return Error{ErrorCode::kUnavailable, "libturbojpeg", "cannot create a compressor"};
  }
  return std::unique_ptr<FrameEncoder>(
      std::make_unique<JpegEncoder>(height, width, quality, handle));
#else
  (void)height;
  (void)width;
  (void)quality;
  return Error{ErrorCode::kUnavailable, "",
               "this build has no libturbojpeg (libturbojpeg0-dev for the target): no JPEG scheme"};
#endif
}

}  // namespace edgegrasp::edge_fw::app
