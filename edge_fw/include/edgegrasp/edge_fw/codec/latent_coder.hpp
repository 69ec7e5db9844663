#pragma once
// The edge's latent → bitstream step: the encoder's int8 latent (already quantized: the last
// conv's output zero point is 0 and its scale is Δ, models/FORMAT.md section 2) is rANS-coded with
// the model's per-channel tables into a caller-owned buffer. No allocation.

#include <cstddef>
#include <cstdint>
#include <span>

#include "edgegrasp/entropy/coding_tables.hpp"
#include "edgegrasp/entropy/rans_encoder.hpp"

namespace edgegrasp::edge_fw::codec {

// Bytes that always suffice for a latent of `values` symbols.
constexpr std::size_t max_bitstream_bytes(std::size_t values) noexcept {
  return entropy::max_encoded_bytes(values);
}

// Codes `latent` (NHWC raster order, tables.channels() channels) into `out`.
entropy::EncodeResult encode_latent(std::span<const std::int8_t> latent,
                                    const entropy::CodingTables& tables,
                                    std::span<std::uint8_t> out) noexcept;

}  // namespace edgegrasp::edge_fw::codec
