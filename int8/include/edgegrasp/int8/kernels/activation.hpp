#pragma once

#include <algorithm>
#include <cstdint>

#include "edgegrasp/int8/kernels/requantize.hpp"

namespace edgegrasp::int8::kernels {

// Fused activations of models/FORMAT.md (the model file's codes).
enum class Activation : std::uint8_t { kNone = 0, kRelu = 1, kLeakyRelu = 2 };

// One channel's requantization: the positive pair, and for LEAKY_RELU the negative pair that
// folds alpha in. For NONE and RELU the negative pair equals the positive one.
struct ChannelQuant {
  std::int32_t multiplier;
  std::int32_t shift;
  std::int32_t neg_multiplier;
  std::int32_t neg_shift;
};

// acc (the int32 pre-activation, whose sign is the real value's sign) → int8 output.
// RELU needs no branch: its act_min is the output zero point, so the clamp is the ReLU.
constexpr std::int8_t activate(std::int32_t acc, const ChannelQuant& q, std::int32_t out_zp,
                               std::int32_t act_min, std::int32_t act_max) noexcept {
  const std::int32_t v = acc >= 0 ? requantize(acc, q.multiplier, q.shift)
                                  : requantize(acc, q.neg_multiplier, q.neg_shift);
  return static_cast<std::int8_t>(std::clamp(out_zp + v, act_min, act_max));
}

}  // namespace edgegrasp::int8::kernels
