#pragma once

#include <cstddef>
#include <cstdint>

#include "edgegrasp/int8/kernels/add_params.hpp"

namespace edgegrasp::int8::kernels::x86 {

// Processes the first n rounded down to 8 elements; returns how many it did (the caller runs the
// reference on the rest). Compiled with -mavx2.
std::size_t add_avx2(const AddParams& p, const std::int8_t* x1, const std::int8_t* x2,
                     std::int8_t* out, std::size_t n) noexcept;
// The same on AVX-512 (F/BW/VL), for the x86-avx512vnni Isa; n rounded down to 16.
std::size_t add_avx512(const AddParams& p, const std::int8_t* x1, const std::int8_t* x2,
                       std::int8_t* out, std::size_t n) noexcept;

}  // namespace edgegrasp::int8::kernels::x86
