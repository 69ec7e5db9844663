#pragma once
// The optimized residual ADD: same results as reference::add, bit for bit. No scratch, no
// packing; `isa` one of supported_isas(), as for conv2d (x86-avx512vnni runs an AVX-512 loop, the
// other Isas of a family share one). out may alias either input exactly (in place, as
// conv2d_rows_add uses it), not partially.

#include <cstdint>
#include <span>

#include "edgegrasp/int8/kernels/add_params.hpp"
#include "edgegrasp/int8/kernels/kernel_config.hpp"

namespace edgegrasp::int8::kernels {

void add(const AddParams& p, Isa isa, std::span<const std::int8_t> x1,
         std::span<const std::int8_t> x2, std::span<std::int8_t> out) noexcept;

}  // namespace edgegrasp::int8::kernels
