#pragma once
// Codec v2's latent bitstream (models/FORMAT.md section 5; a LATENT FRAME's `data` when the model
// HELLO named is a v2 bundle): an 8-byte header (stream_version 2, 3 reserved zero bytes, u32
// z_bytes), the ẑ stream (z_bytes, per channel with h_a's tables), then the y stream (to the end,
// indexed coding with the bundle's scale tables, k = scale_index(h_s(ẑ))). The split of the
// header and the whole decoder (what the server runs) live here, beside the bundle they need.

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "edgegrasp/entropy/coding_tables.hpp"
#include "edgegrasp/int8/codec/codec_bundle.hpp"
#include "edgegrasp/int8/codec/hyperprior.hpp"
#include "edgegrasp/int8/kernels/conv2d.hpp"
#include "edgegrasp/int8/model/graph_runner.hpp"
#include "edgegrasp/int8/result.hpp"

namespace edgegrasp::int8::codec {

inline constexpr std::uint8_t kLatentStreamVersion2 = 2;
inline constexpr std::size_t kLatentStreamV2HeaderSize = 8;
// The smallest rANS stream (the final state alone): 4 bytes, so data holds at least 8 + 4 + 4.
inline constexpr std::size_t kMinRansStreamBytes = 4;

// The header's bytes for a ẑ stream of z_bytes.
constexpr std::array<std::uint8_t, kLatentStreamV2HeaderSize> latent_stream_v2_header(
    std::uint32_t z_bytes) noexcept {
  return {kLatentStreamVersion2,
          0,
          0,
          0,
          static_cast<std::uint8_t>(z_bytes),
          static_cast<std::uint8_t>(z_bytes >> 8),
          static_cast<std::uint8_t>(z_bytes >> 16),
          static_cast<std::uint8_t>(z_bytes >> 24)};
}

// The two streams of `data`, viewed where they lie.
struct LatentStreamV2 {
  std::span<const std::uint8_t> z;  // ẑ's rANS stream
  std::span<const std::uint8_t> y;  // y's indexed rANS stream
};

// Refuses (kBadField, where "latent stream", the message naming the field): data shorter than 16
// bytes, stream_version ≠ 2, non-zero reserved bytes, z_bytes odd, < 4 or > data.size() − 12, and
// a y stream of odd length.
Result<LatentStreamV2> split_latent_stream_v2(std::span<const std::uint8_t> data);

// The decoder's side of one operating point for one latent size: data → ẑ (h_a's tables) →
// h_s → scale indices k → y. Made once (it plans h_s's runners and every buffer); decode()
// allocates nothing except to describe a refusal. It copies what it needs: the bundle need not
// outlive it.
class LatentDecoderV2 {
 public:
  // For a latent of latent_h × latent_w (FRAME's height × width). Refuses what
  // ScaleIndexer::create refuses, a latent at which h_a's output (ẑ as the edge made it) is not
  // the ẑ h_s expects (kUnsupportedShape, where "latent decoder"), and whatever
  // plan_latent_shape refuses for h_a.
  static Result<LatentDecoderV2> create(const CodecBundle& bundle, std::int32_t latent_h,
                                        std::int32_t latent_w,
                                        kernels::Isa isa = kernels::best_isa(),
                                        const model::RunnerOptions& options = {});

  // y, NHWC int8 (latent_shape()), a view valid until the next call. Refuses (kBadField) what
  // split_latent_stream_v2 refuses and a corrupt ẑ or y stream (where "z stream" / "y stream",
  // the message the rANS decoder's: truncated, trailing bytes, bad final state).
  Result<std::span<const std::int8_t>> decode(std::span<const std::uint8_t> data);

  model::TensorShape latent_shape() const noexcept { return latent_; }
  model::TensorShape z_shape() const noexcept { return indexer_.z_shape(); }
  // ẑ of the last successful decode().
  std::span<const std::int8_t> z_hat() const noexcept { return z_; }

 private:
  LatentDecoderV2(ScaleIndexer indexer, entropy::CodingTables z_tables,
                  entropy::CodingTables scale_tables, model::TensorShape latent)
      : indexer_(std::move(indexer)),
        z_tables_(std::move(z_tables)),
        scale_tables_(std::move(scale_tables)),
        latent_(latent) {}
  ScaleIndexer indexer_;
  entropy::CodingTables z_tables_;      // h_a's ENTR
  entropy::CodingTables scale_tables_;  // the bundle's 64
  model::TensorShape latent_;
  std::vector<std::int8_t> z_, y_;
};

}  // namespace edgegrasp::int8::codec
