#pragma once

#include <cstddef>
#include <cstdint>
#include <span>

#include "edgegrasp/entropy/coding_tables.hpp"
#include "edgegrasp/entropy/error.hpp"

namespace edgegrasp::entropy {

struct DecodeResult {
  Error error = Error::kOk;
  std::size_t values_decoded = 0;  // how many of `out` hold decoded values
};

// Decodes exactly out.size() values (channel = index % tables.channels()) from `stream`.
// Refuses, each with its own error: an odd length, a stream that would be read past its end
// (kStreamTruncated), bytes left after the last value (kStreamTrailingBytes) and a final state
// other than 2^16 (kStreamBadFinalState). Never reads outside `stream` or writes outside `out`.
[[nodiscard]] DecodeResult rans_decode(std::span<const std::uint8_t> stream,
                                       const CodingTables& tables,
                                       std::span<std::int8_t> out) noexcept;

}  // namespace edgegrasp::entropy
