#pragma once

#include <cstdint>
#include <span>

#include "edgegrasp/int8/kernels/add_params.hpp"

namespace edgegrasp::int8::kernels::reference {

// Elementwise residual ADD over equal-shaped int8 tensors; out may alias either input.
void add(const AddParams& p, std::span<const std::int8_t> x1, std::span<const std::int8_t> x2,
         std::span<std::int8_t> out) noexcept;

}  // namespace edgegrasp::int8::kernels::reference
