#pragma once

#include <cstddef>
#include <cstdint>

#include "edgegrasp/int8/kernels/activation.hpp"

namespace edgegrasp::int8::kernels {

// Residual ADD with rescale (models/FORMAT.md section 1): both inputs are brought to a common
// scale with 20 bits of headroom, summed, and requantized to the output.
struct AddParams {
  std::int32_t zp1 = 0, zp2 = 0, out_zp = 0;
  std::int32_t m1 = 0, s1 = 0, m2 = 0, s2 = 0;
  ChannelQuant out{};  // m_out/s_out and, for LEAKY_RELU, neg_m_out/neg_s_out
  std::int32_t act_min = -128, act_max = 127;
};

inline constexpr std::int32_t kAddLeftShift = 20;

bool add_is_valid(const AddParams& p) noexcept;

}  // namespace edgegrasp::int8::kernels
