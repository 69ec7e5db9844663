#include "edgegrasp/edge_fw/codec/latent_frame.hpp"

namespace edgegrasp::edge_fw::codec {

void announce_latent(const int8::model::ModelFile& m, protocol::Hello& hello) noexcept {
  hello.schemes |= protocol::scheme_bit(protocol::Scheme::kLatent);
  hello.model_id = wire_model_id(m);
  hello.latent_channels = static_cast<std::uint16_t>(m.latent_channels());
  hello.downsample = m.downsample;
}

void announce_latent(const int8::codec::CodecBundle& bundle, protocol::Hello& hello) noexcept {
  announce_latent(bundle.encoder, hello);
  hello.model_id = wire_model_id(bundle);
}

std::uint64_t wire_model_id(const int8::model::ModelFile& m) noexcept {
  std::uint64_t id = 0;
  for (std::size_t i = 0; i < m.model_id.size(); ++i) id |= std::uint64_t{m.model_id[i]} << (8 * i);
  return id;
}

protocol::FrameView latent_frame_view(const int8::model::ModelFile& m,
                                      int8::model::TensorShape latent, std::int32_t image_h,
                                      std::int32_t image_w, std::span<const std::uint8_t> bitstream,
                                      std::uint64_t capture_us) noexcept {
  protocol::FrameView f;
  f.capture_us = capture_us;
  f.scheme = protocol::Scheme::kLatent;
  f.channels = static_cast<std::uint16_t>(latent.c);
  f.height = static_cast<std::uint16_t>(latent.h);
  f.width = static_cast<std::uint16_t>(latent.w);
  f.image_height = static_cast<std::uint16_t>(image_h);
  f.image_width = static_cast<std::uint16_t>(image_w);
  f.scale = m.latent_step();
  f.zero_point = 0;
  f.data = bitstream;
  return f;
}

protocol::Frame latent_frame(const int8::model::ModelFile& m, int8::model::TensorShape latent,
                             std::int32_t image_h, std::int32_t image_w,
                             std::span<const std::uint8_t> bitstream, std::uint64_t capture_us) {
  return protocol::to_owned(latent_frame_view(m, latent, image_h, image_w, bitstream, capture_us));
}

}  // namespace edgegrasp::edge_fw::codec
