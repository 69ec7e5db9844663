#include "edgegrasp/int8/codec/latent_stream_v2.hpp"

#include <string>

#include "edgegrasp/entropy/rans_decoder.hpp"
#include "edgegrasp/entropy/rans_indexed.hpp"

namespace edgegrasp::int8::codec {
namespace {

std::string num(std::uint64_t v) {
  return std::to_string(v);
}

std::string size_text(const model::TensorShape& s) {
  return std::to_string(s.h) + "x" + std::to_string(s.w) + "x" + std::to_string(s.c);
}

}  // namespace

Result<LatentStreamV2> split_latent_stream_v2(std::span<const std::uint8_t> data) {
  const auto refuse = [](std::string message) {
    return Error{ErrorCode::kBadField, "latent stream", std::move(message)};
  };
  constexpr std::size_t kMin = kLatentStreamV2HeaderSize + 2 * kMinRansStreamBytes;
  if (data.size() < kMin) {
    return refuse("data of " + num(data.size()) + " bytes is shorter than " + num(kMin));
  }
  if (data[0] != kLatentStreamVersion2) {
    return refuse("stream_version " + num(data[0]) + " != 2");
  }
  if (data[1] != 0 || data[2] != 0 || data[3] != 0) return refuse("reserved bytes [1, 4) not 0");
  const std::uint32_t z_bytes =
      static_cast<std::uint32_t>(data[4]) | (static_cast<std::uint32_t>(data[5]) << 8) |
      (static_cast<std::uint32_t>(data[6]) << 16) | (static_cast<std::uint32_t>(data[7]) << 24);
  const std::size_t z_max = data.size() - kLatentStreamV2HeaderSize - kMinRansStreamBytes;
  if (z_bytes % 2 != 0 || z_bytes < kMinRansStreamBytes || z_bytes > z_max) {
    return refuse("z_bytes " + num(z_bytes) + " not even in [4, " + num(z_max) + "]");
  }
  LatentStreamV2 s;
  s.z = data.subspan(kLatentStreamV2HeaderSize, z_bytes);
  s.y = data.subspan(kLatentStreamV2HeaderSize + z_bytes);
  if (s.y.size() % 2 != 0) return refuse("y stream of " + num(s.y.size()) + " bytes (odd)");
  return s;
}

Result<LatentDecoderV2> LatentDecoderV2::create(const CodecBundle& bundle, std::int32_t latent_h,
                                                std::int32_t latent_w, kernels::Isa isa,
                                                const model::RunnerOptions& options) {
  auto indexer = ScaleIndexer::create(bundle.hyper_decoder, latent_h, latent_w, isa, options);
  if (!indexer) return indexer.error();
  // ẑ as the edge makes it: h_a's output at this latent size, which must be what h_s reads.
  const auto z = model::plan_latent_shape(bundle.hyper_encoder, latent_h, latent_w);
  if (!z) return z.error();
  const model::TensorShape want = indexer->z_shape();
  if (z->h != want.h || z->w != want.w || z->c != want.c) {
    return Error{ErrorCode::kUnsupportedShape, "latent decoder",
                 "the hyper-encoder's output " + size_text(*z) +
                     " is not the hyper-decoder's input " + size_text(want)};
  }
  const model::TensorShape latent{latent_h, latent_w,
                                  static_cast<std::int32_t>(bundle.encoder.latent_channels())};
  LatentDecoderV2 d(std::move(indexer).value(), bundle.hyper_encoder.tables, bundle.scale_tables,
                    latent);
  d.z_.resize(want.elements());
  d.y_.resize(latent.elements());
  return d;
}

Result<std::span<const std::int8_t>> LatentDecoderV2::decode(std::span<const std::uint8_t> data) {
  const auto streams = split_latent_stream_v2(data);
  if (!streams) return streams.error();
  const auto corrupt = [](const char* where, entropy::Error e) {
    return Error{ErrorCode::kBadField, where, std::string(entropy::to_string(e))};
  };
  const entropy::DecodeResult z = entropy::rans_decode(streams->z, z_tables_, z_);
  if (z.error != entropy::Error::kOk) return corrupt("z stream", z.error);
  const auto k = indexer_.run(z_);
  if (!k) return k.error();
  const entropy::DecodeResult y = entropy::rans_decode_indexed(streams->y, *k, scale_tables_, y_);
  if (y.error != entropy::Error::kOk) return corrupt("y stream", y.error);
  return std::span<const std::int8_t>(y_);
}

}  // namespace edgegrasp::int8::codec
