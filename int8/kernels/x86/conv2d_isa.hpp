#pragma once
// The x86 microkernels, each defined in a TU compiled for its instruction set.

#include <cstdint>

#include "../ukernel_args.hpp"

namespace edgegrasp::int8::kernels::x86 {

// vpmaddwd on int16 (input + 128, weights sign-extended): MR 4 pixels × NB 1 block.
inline constexpr std::int32_t kAvx2Mr = 4;
inline constexpr std::int32_t kAvx2Nb = 1;
void ukernel_avx2(const detail::UkernelArgs<std::int16_t>& a, std::int32_t pixels,
                  std::int32_t blocks) noexcept;

// vpdpbusd on uint8 (input + 128) × int8 weights: MR 6 pixels × NB 4 blocks (24 zmm accumulators).
inline constexpr std::int32_t kVnniMr = 6;
inline constexpr std::int32_t kVnniNb = 4;
void ukernel_avx512vnni(const detail::UkernelArgs<std::uint8_t>& a, std::int32_t pixels,
                        std::int32_t blocks) noexcept;

}  // namespace edgegrasp::int8::kernels::x86
