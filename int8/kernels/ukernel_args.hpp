#pragma once
// Plain data handed from the portable tile loop to an Isa's microkernel. Deliberately free of
// inline functions: the microkernel TUs are compiled with -mavx512*/+dotprod flags, and any inline
// function they emitted could be picked by the linker for code that runs on a CPU without them.

#include <cstddef>
#include <cstdint>

namespace edgegrasp::int8::kernels::detail {

struct QuantArrays {
  const std::int32_t* bias;
  const std::int32_t* mult;
  const std::int32_t* exponent;
  const std::int32_t* neg_mult;
  const std::int32_t* neg_exponent;
};

// What one microkernel call computes: `pixels` consecutive output pixels of one output row, for
// the output channels [oc0, oc0 + blocks·16) ∩ [0, out_ch).
template <typename T>
struct UkernelArgs {
  const T* in;                // window origin of the first pixel (filter_y = filter_x = 0)
  std::ptrdiff_t pixel_step;  // elements between consecutive pixels' windows: stride_w·ic_pad
  std::ptrdiff_t row_step;    // elements between filter rows: padded_w·ic_pad
  std::int32_t k_h;
  std::int32_t row_k;              // k_w·ic_pad, reduction elements per filter row
  const std::byte* weights;        // first block's weights
  std::size_t block_weight_bytes;  // bytes per 16-channel block
  QuantArrays quant;               // already offset to oc0
  std::int8_t* out;                // output of the first pixel at oc0
  std::ptrdiff_t out_pixel_step;   // out_ch
  std::int32_t oc_valid;           // output channels to store, ≤ blocks·16
  std::int32_t out_zp, act_min, act_max;
};

// A microkernel: computes `pixels` (1 … its MR) pixels × `blocks` (1 … its NB) 16-channel blocks.
template <typename T>
using Ukernel = void (*)(const UkernelArgs<T>& args, std::int32_t pixels,
                         std::int32_t blocks) noexcept;

}  // namespace edgegrasp::int8::kernels::detail
