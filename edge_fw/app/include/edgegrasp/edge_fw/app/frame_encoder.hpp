#pragma once
// One captured RGB image -> the FRAME a scheme puts on the wire (protocol/SPEC.md §5.3):
//   LATENT  the int8 learned encoder and the rANS coder (the collaborative scheme); codec v1 (an
//           encoder file, per-channel tables) or v2 (a codec bundle: the scale hyperprior)
//   JPEG    libturbojpeg at a configured quality (edge offloading with compression)
//   RAW     the pixels as captured (the paper's pure edge offloading)
// Each encoder is planned once for a fixed image size and reuses its buffers: after the first
// frame, encode() allocates only if the caller's Frame::data has less capacity than needed.
#include <cstdint>
#include <memory>
#include <span>
#include <string>

#include "edgegrasp/edge_fw/result.hpp"
#include "edgegrasp/int8/codec/codec_bundle.hpp"
#include "edgegrasp/int8/model/encoder.hpp"
#include "edgegrasp/int8/model/model_file.hpp"
#include "edgegrasp/protocol/messages.hpp"

namespace edgegrasp::edge_fw::app {

class FrameEncoder {
 public:
  virtual ~FrameEncoder() = default;
  virtual protocol::Scheme scheme() const = 0;
  // A short stable name for logs and configuration: "latent:encoder_1", "jpeg:q75", "raw".
  virtual const std::string& name() const = 0;
  // `rgb` is height x width x 3 (the size given at construction). Writes the whole FRAME into
  // `out`; refuses with kInvalidArgument ("input": the image has the wrong size) or
  // kCodingFailed (where: the encoder's name), leaving `out` unspecified.
  virtual Result<void> encode(std::span<const std::uint8_t> rgb, std::uint64_t capture_us,
                              protocol::Frame& out) = 0;
};

// The model's step and shapes come from the .egm; `model` must outlive the encoder. Refuses as
// int8::model::Encoder::create does (a size or thread count it cannot plan).
Result<std::unique_ptr<FrameEncoder>> make_latent_encoder(const int8::model::ModelFile& model,
                                                          std::string name, std::int32_t height,
                                                          std::int32_t width,
                                                          std::uint32_t threads);
// Codec v2: FRAME data is the v2 stream (codec::LatentEncoderV2: header, ẑ, y), the other FRAME
// fields as v1's (y's shape, the encoder's Δ, zero point 0). `bundle` must outlive the encoder.
// Refuses as codec::LatentEncoderV2::create does.
Result<std::unique_ptr<FrameEncoder>> make_latent_encoder_v2(const int8::codec::CodecBundle& bundle,
                                                             std::string name, std::int32_t height,
                                                             std::int32_t width,
                                                             std::uint32_t threads);
std::unique_ptr<FrameEncoder> make_raw_encoder(std::int32_t height, std::int32_t width);
// Refuses with kUnavailable when this build has no libturbojpeg, kInvalidArgument when the
// quality is not 1..100.
Result<std::unique_ptr<FrameEncoder>> make_jpeg_encoder(std::int32_t height, std::int32_t width,
                                                        int quality);
bool have_jpeg() noexcept;

}  // namespace edgegrasp::edge_fw::app
