#pragma once

#include <cstdint>
#include <span>

#include "edgegrasp/int8/kernels/depth_to_space_params.hpp"

namespace edgegrasp::int8::kernels::reference {

// The specification of DEPTH_TO_SPACE (PyTorch's pixel_shuffle order, in NHWC):
//   out[y·b + dy][x·b + dx][c] = in[y][x][(c·b + dy)·b + dx].
// A copy, no arithmetic: zero point and scale pass through. It moves ≤ 1/9 of the bytes a 3×3
// conv on the same tensor reads, so it has no optimized variant.
// Preconditions: depth_to_space_is_valid(p), in.size() == out.size() ==
// depth_to_space_elements(p), in and out do not overlap.
void depth_to_space(const DepthToSpaceParams& p, std::span<const std::int8_t> in,
                    std::span<std::int8_t> out) noexcept;

}  // namespace edgegrasp::int8::kernels::reference
