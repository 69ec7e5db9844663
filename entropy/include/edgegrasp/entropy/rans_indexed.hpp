#pragma once
// Indexed coding (codec v2, the scale hyperprior): value i is coded with table table_index[i] of a
// table set instead of the table of its channel. A CodingTables holds the set (table k is its
// "channel" k; at most kMaxChannels tables). Value i's one or three symbols come i-th in the
// forward list, so the state machine, the escape and the byte layout are models/FORMAT.md
// section 3's; with table_index[i] = i % tables.channels() the stream is rans_encode()'s.
// training/codec/rans.py (encode_indexed / decode_indexed) is the reference.

#include <cstddef>
#include <cstdint>
#include <span>

#include "edgegrasp/entropy/coding_tables.hpp"
#include "edgegrasp/entropy/error.hpp"
#include "edgegrasp/entropy/rans_decoder.hpp"
#include "edgegrasp/entropy/rans_encoder.hpp"

namespace edgegrasp::entropy {

// Encodes `values` (any order the decoder repeats, NHWC raster order for a latent), value i with
// table table_index[i], into `out`, which the caller owns; nothing is allocated. Refuses
// table_index.size() != values.size() (kIndexCountMismatch) and an index ≥ tables.channels()
// (kTableIndexRange). max_encoded_bytes() suffices; kOutputTooSmall and the refusals leave the
// contents of `out` unspecified.
[[nodiscard]] EncodeResult rans_encode_indexed(std::span<const std::int8_t> values,
                                               std::span<const std::uint8_t> table_index,
                                               const CodingTables& tables,
                                               std::span<std::uint8_t> out) noexcept;

// Decodes exactly out.size() values, value i with table table_index[i], from `stream`. Refuses
// what rans_decode() refuses, table_index.size() != out.size() (kIndexCountMismatch) and an index
// ≥ tables.channels() (kTableIndexRange, values_decoded = its position). Never reads outside
// `stream` or `table_index`, never writes outside `out`.
[[nodiscard]] DecodeResult rans_decode_indexed(std::span<const std::uint8_t> stream,
                                               std::span<const std::uint8_t> table_index,
                                               const CodingTables& tables,
                                               std::span<std::int8_t> out) noexcept;

}  // namespace edgegrasp::entropy
