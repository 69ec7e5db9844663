#include "edgegrasp/edge_fw/codec/latent_encoder_v2.hpp"

#include <algorithm>
#include <string>

#include "edgegrasp/edge_fw/codec/latent_coder.hpp"
#include "edgegrasp/entropy/rans_indexed.hpp"
#include "edgegrasp/int8/codec/latent_stream_v2.hpp"

namespace edgegrasp::edge_fw::codec {

Result<LatentEncoderV2> LatentEncoderV2::create(const int8::codec::CodecBundle& bundle,
                                                std::int32_t height, std::int32_t width,
                                                int8::kernels::Isa isa,
                                                const int8::model::RunnerOptions& options) {
  auto encoder = int8::model::Encoder::create(bundle.encoder, height, width, isa, options);
  if (!encoder) return encoder.error();
  const int8::model::TensorShape y = encoder->latent_shape();
  auto ha = int8::codec::HyperEncoder::create(bundle.hyper_encoder, y.h, y.w, isa, options);
  if (!ha) return ha.error();
  auto si = int8::codec::ScaleIndexer::create(bundle.hyper_decoder, y.h, y.w, isa, options);
  if (!si) return si.error();
  const int8::model::TensorShape z = ha->z_shape();
  const int8::model::TensorShape zs = si->z_shape();
  if (z.h != zs.h || z.w != zs.w || z.c != zs.c) {
    return Error{ErrorCode::kUnsupportedShape, "latent encoder v2",
                 "the hyper-encoder's output " + std::to_string(z.h) + "x" + std::to_string(z.w) +
                     "x" + std::to_string(z.c) + " is not the hyper-decoder's input " +
                     std::to_string(zs.h) + "x" + std::to_string(zs.w) + "x" +
                     std::to_string(zs.c)};
  }
  LatentEncoderV2 e(std::move(encoder).value(), std::move(ha).value(), std::move(si).value(),
                    bundle.scale_tables);
  e.latent_tensor_ = bundle.encoder.latent_op().out_tensor;
  e.data_.resize(int8::codec::kLatentStreamV2HeaderSize + max_bitstream_bytes(z.elements()) +
                 max_bitstream_bytes(y.elements()));
  return e;
}

Result<std::span<const std::uint8_t>> LatentEncoderV2::encode(std::span<const std::uint8_t> rgb) {
  const auto failed = [](const char* what, entropy::Error e) {
    return Error{ErrorCode::kCodingFailed, "latent encoder v2",
                 std::string(what) + " rANS coding failed: " + std::string(entropy::to_string(e))};
  };
  const auto y = encoder_.run(rgb);
  if (!y) return y.error();  // "input: image of N bytes, expected HxWx3"
  const auto z = hyper_encoder_.run(*y);
  if (!z) return z.error();
  const std::span<std::uint8_t> out(data_);
  const auto ez = encode_latent(
      *z, hyper_encoder_.z_tables(),
      out.subspan(int8::codec::kLatentStreamV2HeaderSize, max_bitstream_bytes(z->size())));
  if (ez.error != entropy::Error::kOk) return failed("z", ez.error);
  const auto k = indexer_.run(*z);
  if (!k) return k.error();
  const auto ey = entropy::rans_encode_indexed(
      *y, *k, scale_tables_, out.subspan(int8::codec::kLatentStreamV2HeaderSize + ez.bytes));
  if (ey.error != entropy::Error::kOk) return failed("y", ey.error);
  const auto header = int8::codec::latent_stream_v2_header(static_cast<std::uint32_t>(ez.bytes));
  std::copy(header.begin(), header.end(), out.begin());
  z_bytes_ = ez.bytes;
  return std::span<const std::uint8_t>(
      out.first(int8::codec::kLatentStreamV2HeaderSize + ez.bytes + ey.bytes));
}

}  // namespace edgegrasp::edge_fw::codec
