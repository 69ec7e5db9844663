#pragma once

#include <cstddef>
#include <cstdint>
#include <span>

#include "edgegrasp/int8/kernels/activation.hpp"

namespace edgegrasp::int8::kernels {

// Shape and quantization of one CONV2D (models/FORMAT.md section 1). NHWC, batch 1.
struct Conv2dParams {
  std::int32_t in_h = 0, in_w = 0, in_ch = 0, out_ch = 0;
  std::int32_t k_h = 1, k_w = 1, stride_h = 1, stride_w = 1;
  std::int32_t pad_top = 0, pad_bottom = 0, pad_left = 0, pad_right = 0;
  std::int32_t in_zp = 0, out_zp = 0;
  Activation activation = Activation::kNone;
  std::int32_t act_min = -128, act_max = 127;
};

// The per-channel data, all views of caller-owned memory. weights: OHWI, out_ch·k_h·k_w·in_ch;
// the others out_ch long. For NONE/RELU neg_* may alias multiplier/shift.
struct Conv2dWeights {
  std::span<const std::int8_t> weights;
  std::span<const std::int32_t> bias;
  std::span<const std::int32_t> multiplier;
  std::span<const std::int32_t> shift;
  std::span<const std::int32_t> neg_multiplier;
  std::span<const std::int32_t> neg_shift;
};

constexpr std::int32_t conv2d_out_h(const Conv2dParams& p) noexcept {
  return (p.in_h + p.pad_top + p.pad_bottom - p.k_h) / p.stride_h + 1;
}
constexpr std::int32_t conv2d_out_w(const Conv2dParams& p) noexcept {
  return (p.in_w + p.pad_left + p.pad_right - p.k_w) / p.stride_w + 1;
}
constexpr std::size_t conv2d_in_elements(const Conv2dParams& p) noexcept {
  return static_cast<std::size_t>(p.in_h) * static_cast<std::size_t>(p.in_w) *
         static_cast<std::size_t>(p.in_ch);
}
constexpr std::size_t conv2d_out_elements(const Conv2dParams& p) noexcept {
  return static_cast<std::size_t>(conv2d_out_h(p)) * static_cast<std::size_t>(conv2d_out_w(p)) *
         static_cast<std::size_t>(p.out_ch);
}

// True when the params satisfy section 1 (and the accumulator budget) and the spans fit them.
// Kernels assume this holds; the model loader guarantees it for every op it accepts.
bool conv2d_is_valid(const Conv2dParams& p, const Conv2dWeights& w) noexcept;

}  // namespace edgegrasp::int8::kernels
