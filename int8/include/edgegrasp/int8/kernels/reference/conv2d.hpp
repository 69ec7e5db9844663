#pragma once

#include <cstdint>
#include <span>

#include "edgegrasp/int8/kernels/conv2d_params.hpp"

namespace edgegrasp::int8::kernels::reference {

// The specification of CONV2D: every optimized kernel must equal it bit for bit. No scratch.
// Preconditions: conv2d_is_valid(p, w), in.size() == conv2d_in_elements(p),
// out.size() == conv2d_out_elements(p).
void conv2d(const Conv2dParams& p, const Conv2dWeights& w, std::span<const std::int8_t> in,
            std::span<std::int8_t> out) noexcept;

}  // namespace edgegrasp::int8::kernels::reference
