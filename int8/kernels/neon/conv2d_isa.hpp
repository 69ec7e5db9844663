#pragma once
// The NEON microkernels. conv2d_dotprod.cpp is compiled with -march=armv8.2-a+dotprod and
// reached only when HWCAP reports ASIMDDP.

#include <cstdint>

#include "../ukernel_args.hpp"
#include "edgegrasp/int8/kernels/kernel_config.hpp"

namespace edgegrasp::int8::kernels::neon {

// vmlal_n_s16 on int16: 16 channels = 4 int32x4 accumulators per pixel.
#if defined(__aarch64__)
inline constexpr std::int32_t kNeonMr = 4;  // 16 accumulators of 32 q-registers
#else
inline constexpr std::int32_t kNeonMr = 2;  // armv7 has 16 q-registers: 8 accumulators
#endif
inline constexpr std::int32_t kNeonNb = 1;
void ukernel_neon(const detail::UkernelArgs<std::int16_t>& a, std::int32_t pixels,
                  std::int32_t blocks) noexcept;

// vmull_s8/vmlal_s8 pairs into int16, vpadalq_s16 into int32 (budget in conv2d_mull.cpp).
inline constexpr std::int32_t kMullMr = kNeonMr;  // same accumulators: 4 int32x4 per pixel
inline constexpr std::int32_t kMullNb = 1;
void ukernel_mull(const detail::UkernelArgs<std::int8_t>& a, std::int32_t pixels,
                  std::int32_t blocks) noexcept;

#if defined(EDGEGRASP_KERNELS_NEON_DOTPROD)
// sdot (vdotq_s32) on int8 × int8: 4 pixels × 16 channels = 16 accumulators.
inline constexpr std::int32_t kDotMr = 4;
inline constexpr std::int32_t kDotNb = 1;
void ukernel_dotprod(const detail::UkernelArgs<std::int8_t>& a, std::int32_t pixels,
                     std::int32_t blocks) noexcept;
#endif

}  // namespace edgegrasp::int8::kernels::neon
