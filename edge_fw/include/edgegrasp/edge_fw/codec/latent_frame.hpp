#pragma once
// What the edge puts on the wire for one encoded image (protocol/SPEC.md §5.1, §5.3): the model
// id HELLO announces and the LATENT FRAME that carries the bitstream.
#include <cstdint>
#include <span>

#include "edgegrasp/int8/codec/codec_bundle.hpp"
#include "edgegrasp/int8/model/encoder.hpp"
#include "edgegrasp/int8/model/model_file.hpp"
#include "edgegrasp/protocol/message_view.hpp"
#include "edgegrasp/protocol/messages.hpp"

namespace edgegrasp::edge_fw::codec {

// HELLO's model_id: the file's 8 id bytes read little-endian.
std::uint64_t wire_model_id(const int8::model::ModelFile& m) noexcept;
// A codec v2 bundle's: the bundle's 8 id bytes read little-endian (int8/codec/codec_bundle.hpp).
using int8::codec::wire_model_id;

// What HELLO says about the LATENT scheme of `m`: the scheme bit (added to the others already
// set), model_id, latent_channels and downsample. Every robot-side client builds HELLO with it.
void announce_latent(const int8::model::ModelFile& m, protocol::Hello& hello) noexcept;
// The same for a codec v2 bundle: model_id is the bundle's id (wire_model_id(bundle), so the
// server picks the v2 stream layout by it), latent_channels and downsample its encoder's.
void announce_latent(const int8::codec::CodecBundle& bundle, protocol::Hello& hello) noexcept;

// A LATENT FRAME: the latent's shape (the encoder's latent_shape()), the captured image size, the
// model's step Δ as `scale`, zero point 0 and the rANS bitstream, viewed where it lies (no copy;
// valid while `bitstream` is). protocol::encode() puts it on the wire from there. Codec v2 is the
// same FRAME with the bundle's encoder as `m` and the whole v2 stream as `bitstream`.
protocol::FrameView latent_frame_view(const int8::model::ModelFile& m,
                                      int8::model::TensorShape latent, std::int32_t image_h,
                                      std::int32_t image_w, std::span<const std::uint8_t> bitstream,
                                      std::uint64_t capture_us = 0) noexcept;

// The same FRAME owning a copy of the bitstream, for callers that keep it.
protocol::Frame latent_frame(const int8::model::ModelFile& m, int8::model::TensorShape latent,
                             std::int32_t image_h, std::int32_t image_w,
                             std::span<const std::uint8_t> bitstream, std::uint64_t capture_us = 0);

}  // namespace edgegrasp::edge_fw::codec
