#pragma once

#include <cstdint>
#include <span>

namespace edgegrasp::int8::model {

// uint8 RGB (interleaved, height×width×3) → the network input tensor (models/FORMAT.md
// sections 1–2): q = pixel − 128, padded on the bottom and right to padded_h×padded_w by edge
// replication. Preconditions: padded_h ≥ height ≥ 1, padded_w ≥ width ≥ 1, sizes match the spans.
void preprocess_rgb(std::span<const std::uint8_t> rgb, std::int32_t height, std::int32_t width,
                    std::int32_t padded_h, std::int32_t padded_w,
                    std::span<std::int8_t> out) noexcept;

// The same for output rows [row_begin, row_end) only (0 ≤ row_begin ≤ row_end ≤ padded_h): each
// output row depends on one input row, so calls on disjoint ranges write disjoint memory and
// together equal preprocess_rgb.
void preprocess_rgb_rows(std::span<const std::uint8_t> rgb, std::int32_t height, std::int32_t width,
                         std::int32_t padded_w, std::span<std::int8_t> out, std::int32_t row_begin,
                         std::int32_t row_end) noexcept;

}  // namespace edgegrasp::int8::model
