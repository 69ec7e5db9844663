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

#include "edgegrasp/edge_fw/codec/codec_bundle.hpp"
#include "edgegrasp/edge_fw/codec/hyperprior.hpp"
#include "edgegrasp/edge_fw/kernels/conv2d.hpp"
#include "edgegrasp/edge_fw/model/encoder.hpp"
#include "edgegrasp/edge_fw/result.hpp"

namespace edgegrasp::edge_fw::codec {

class LatentEncoderV2 {
 public:
  // For height × width RGB images; the three networks are planned with `options` (threads
  // included). Refuses what model::Encoder::create, HyperEncoder::create and ScaleIndexer::create
  // refuse at these sizes. Copies what it needs: the bundle need not outlive it.
  static Result<LatentEncoderV2> create(const CodecBundle& bundle, std::int32_t height,
                                        std::int32_t width, kernels::Isa isa = kernels::best_isa(),
                                        const model::RunnerOptions& options = {});

  // The whole v2 data for `rgb` (height × width × 3), a view valid until the next call. Refuses
  // (kInvalidArgument, "input") an image of the wrong size, (kCodingFailed, "latent encoder v2")
  // a stream the rANS coder refuses.
  Result<std::span<const std::uint8_t>> encode(std::span<const std::uint8_t> rgb);

  // y of the last encode() (NHWC int8, latent_shape()), and its ẑ.
  std::span<const std::int8_t> latent() const noexcept { return encoder_.tensor(latent_tensor_); }
  model::TensorShape latent_shape() const noexcept { return encoder_.latent_shape(); }
  model::TensorShape z_shape() const noexcept { return hyper_encoder_.z_shape(); }
  // ẑ's stream length in the last encode() (the header's z_bytes).
  std::size_t z_bytes() const noexcept { return z_bytes_; }
  const model::Encoder& encoder() const noexcept { return encoder_; }
  // Multiply-accumulates per image: the encoder, h_a and h_s.
  std::uint64_t macs() const noexcept {
    return encoder_.macs() + hyper_encoder_.runner().macs() + indexer_.macs();
  }

 private:
  LatentEncoderV2(model::Encoder e, HyperEncoder ha, ScaleIndexer si, entropy::CodingTables t)
      : encoder_(std::move(e)),
        hyper_encoder_(std::move(ha)),
        indexer_(std::move(si)),
        scale_tables_(std::move(t)) {}
  model::Encoder encoder_;
  HyperEncoder hyper_encoder_;
  ScaleIndexer indexer_;
  entropy::CodingTables scale_tables_;
  std::uint32_t latent_tensor_ = 0;
  std::vector<std::uint8_t> data_;  // header + the largest ẑ stream + the largest y stream
  std::size_t z_bytes_ = 0;
};

}  // namespace edgegrasp::edge_fw::codec
