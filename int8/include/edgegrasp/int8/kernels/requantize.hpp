#pragma once
// The one requantization helper of models/FORMAT.md section 1 (TFLite's reference arithmetic).
// Every kernel — reference, NEON, x86 — produces exactly requantize(acc, multiplier, shift).

#include <cstdint>
#include <limits>

namespace edgegrasp::int8::kernels {

// Saturating rounding doubling high multiply: round(a·b / 2^31), ties as TFLite (the nudge).
constexpr std::int32_t srdhm(std::int32_t a, std::int32_t b) noexcept {
  constexpr std::int32_t kMin = std::numeric_limits<std::int32_t>::min();
  if (a == kMin && b == kMin) return std::numeric_limits<std::int32_t>::max();
  const std::int64_t ab = static_cast<std::int64_t>(a) * static_cast<std::int64_t>(b);
  const std::int64_t nudge = ab >= 0 ? (std::int64_t{1} << 30) : (1 - (std::int64_t{1} << 30));
  return static_cast<std::int32_t>((ab + nudge) / (std::int64_t{1} << 31));  // truncates to zero
}

// Rounding divide by 2^exponent, exponent in [0, 31], ties away from zero.
constexpr std::int32_t rdbpot(std::int32_t x, std::int32_t exponent) noexcept {
  const std::int32_t mask = static_cast<std::int32_t>((std::int64_t{1} << exponent) - 1);
  const std::int32_t remainder = x & mask;
  const std::int32_t threshold = (mask >> 1) + (x < 0 ? 1 : 0);
  return (x >> exponent) + (remainder > threshold ? 1 : 0);  // >> is arithmetic (C++20)
}

// x · multiplier · 2^(shift − 31), multiplier in [2^30, 2^31), shift in [−31, 0].
constexpr std::int32_t requantize(std::int32_t x, std::int32_t multiplier,
                                  std::int32_t shift) noexcept {
  return rdbpot(srdhm(x, multiplier), -shift);
}

// The SIMD paths compute srdhm as (a·b + 2^30) >> 31 in 64 bits. That equals srdhm() for every
// a when b is a valid multiplier (b ≠ INT32_MIN): for a·b < 0 the truncating division of
// (a·b + 1 − 2^30) equals the floor of (a·b + 1 − 2^30 + 2^31 − 1) / 2^31 = (a·b + 2^30) / 2^31.
// Checked exhaustively over edge values and randomly in tests/int8/kernels/requantize_test.cpp.
constexpr std::int32_t srdhm_floor_form(std::int32_t a, std::int32_t b) noexcept {
  const std::int64_t ab = static_cast<std::int64_t>(a) * static_cast<std::int64_t>(b);
  return static_cast<std::int32_t>((ab + (std::int64_t{1} << 30)) >> 31);
}

inline constexpr std::int32_t kMinMultiplier = std::int32_t{1} << 30;
inline constexpr std::int32_t kMinShift = -31;
inline constexpr std::int32_t kMaxShift = 0;

}  // namespace edgegrasp::int8::kernels
