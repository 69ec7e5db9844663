#pragma once

#include <cstddef>
#include <cstdint>
#include <span>

#include "edgegrasp/entropy/coding_tables.hpp"
#include "edgegrasp/entropy/error.hpp"

namespace edgegrasp::entropy {

// Upper bound of the stream size for `value_count` values: each value is at most three rANS
// symbols (escape + two nibbles), each symbol renormalizes at most once (x < 2^32 and
// x_max = f·2^16 ≥ 2^16, so one 16-bit emit always brings x below x_max), plus the final 4 bytes.
[[nodiscard]] constexpr std::size_t max_encoded_bytes(std::size_t value_count) noexcept {
  return 6 * value_count + 4;
}

struct EncodeResult {
  Error error = Error::kOk;
  std::size_t bytes = 0;  // stream length, written to out[0, bytes)
};

// Encodes `values` (NHWC raster order, channel = index % tables.channels()) into `out`, which the
// caller owns; nothing is allocated. The stream is models/FORMAT.md section 3 bit for bit.
// kOutputTooSmall leaves the contents of `out` unspecified; max_encoded_bytes() always suffices.
[[nodiscard]] EncodeResult rans_encode(std::span<const std::int8_t> values,
                                       const CodingTables& tables,
                                       std::span<std::uint8_t> out) noexcept;

}  // namespace edgegrasp::entropy
