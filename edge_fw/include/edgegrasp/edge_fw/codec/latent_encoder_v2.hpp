#pragma once
// Codec v2 on the edge: one RGB image → the v2 latent bitstream (models/FORMAT.md section 5, a
// LATENT FRAME's whole `data`): the int8 encoder → y → h_a → ẑ → ẑ's stream (h_a's factorized
// tables, the v1 coder) → h_s → scale indices k → y's stream (indexed coding, the bundle's 64
// scale tables), behind the 8-byte header. The mirror of LatentDecoderV2 (latent_stream_v2.hpp).
// Planned once for one image size; encode() allocates nothing (every buffer is made at create()).

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "edgegrasp/edge_fw/result.hpp"
#include "edgegrasp/int8/codec/codec_bundle.hpp"
#include "edgegrasp/int8/codec/hyperprior.hpp"
#include "edgegrasp/int8/kernels/conv2d.hpp"
#include "edgegrasp/int8/model/encoder.hpp"

namespace edgegrasp::edge_fw::codec {

class LatentEncoderV2 {
 public:
  // For height × width RGB images; the three networks are planned with `options` (threads
  // included). Refuses what int8::model::Encoder::create, HyperEncoder::create and
  // ScaleIndexer::create refuse at these sizes. Copies what it needs: the bundle need not outlive
  // it.
  static Result<LatentEncoderV2> create(const int8::codec::CodecBundle& bundle, std::int32_t height,
                                        std::int32_t width,
                                        int8::kernels::Isa isa = int8::kernels::best_isa(),
                                        const int8::model::RunnerOptions& options = {});

  // The whole v2 data for `rgb` (height × width × 3), a view valid until the next call. Refuses
  // (kInvalidArgument, "input") an image of the wrong size, (kCodingFailed, "latent encoder v2")
  // a stream the rANS coder refuses.
  Result<std::span<const std::uint8_t>> encode(std::span<const std::uint8_t> rgb);

  // y of the last encode() (NHWC int8, latent_shape()), and its ẑ.
  std::span<const std::int8_t> latent() const noexcept { return encoder_.tensor(latent_tensor_); }
  int8::model::TensorShape latent_shape() const noexcept { return encoder_.latent_shape(); }
  int8::model::TensorShape z_shape() const noexcept { return hyper_encoder_.z_shape(); }
  // ẑ's stream length in the last encode() (the header's z_bytes).
  std::size_t z_bytes() const noexcept { return z_bytes_; }
  const int8::model::Encoder& encoder() const noexcept { return encoder_; }
  // Multiply-accumulates per image: the encoder, h_a and h_s.
  std::uint64_t macs() const noexcept {
    return encoder_.macs() + hyper_encoder_.runner().macs() + indexer_.macs();
  }

 private:
  LatentEncoderV2(int8::model::Encoder e, int8::codec::HyperEncoder ha,
                  int8::codec::ScaleIndexer si, entropy::CodingTables t)
      : encoder_(std::move(e)),
        hyper_encoder_(std::move(ha)),
        indexer_(std::move(si)),
        scale_tables_(std::move(t)) {}
  int8::model::Encoder encoder_;
  int8::codec::HyperEncoder hyper_encoder_;
  int8::codec::ScaleIndexer indexer_;
  entropy::CodingTables scale_tables_;
  std::uint32_t latent_tensor_ = 0;
  std::vector<std::uint8_t> data_;  // header + the largest ẑ stream + the largest y stream
  std::size_t z_bytes_ = 0;
};

}  // namespace edgegrasp::edge_fw::codec
