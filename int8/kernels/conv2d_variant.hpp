#pragma once
// Private to the optimized kernels: an Isa variant of CONV2D as data (XNNPACK's ukernel config
// tables are the model). Each family folder lists its variants in one table, best first
// (x86/conv2d.cpp, neon/conv2d.cpp); the entry points of conv2d.hpp, the same for every family,
// look the Isa up there (conv2d_common.cpp). Adding a variant (SVE2, Helium) is a microkernel TU
// and one row. Baseline TUs only: a microkernel TU includes ukernel_args.hpp and tile_dispatch.hpp.

#include <cstddef>
#include <cstdint>
#include <span>

#include "edgegrasp/int8/kernels/conv2d_params.hpp"
#include "edgegrasp/int8/kernels/kernel_config.hpp"
#include "packed_conv2d.hpp"
#include "ukernel_args.hpp"

namespace edgegrasp::int8::kernels::detail {

// Fills the weight section of the packed buffer in the variant's order (pack_k_groups or the
// family's own).
using PackWeightsFn = void (*)(const Conv2dParams& p, const PackedLayout& l, const Conv2dWeights& w,
                               std::byte* dst) noexcept;
// pad_input for the variant's element type.
using PadRowsFn = void (*)(const Conv2dParams& p, const PackedLayout& l,
                           std::span<const std::int8_t> in, std::int32_t input_offset,
                           std::byte* scratch, std::int32_t y_begin, std::int32_t y_end) noexcept;
// run_tiles for the variant's element type, tile and microkernel; `fused` may be null.
using RunRowsFn = void (*)(const Conv2dParams& p, const PackedLayout& l, const std::byte* packed,
                           const std::byte* scratch, std::int8_t* out, std::int32_t y_begin,
                           std::int32_t y_end, const RowAdd* fused) noexcept;

enum class Pick : std::uint8_t {
  kMayBeBest,  // best_isa() picks the first available row of this kind
  kNeverBest,  // listed by supported_isas() (so every test covers it), never best_isa()
};

// One row of a family's table.
struct Conv2dVariant {
  Isa isa;
  bool (*available)() noexcept;  // does the running CPU have it (CPUID, HWCAP)
  Pick pick;
  std::size_t elem_bytes;      // of scratch and of packed weights
  std::int32_t input_offset;   // scratch holds x + input_offset (packed_conv2d.hpp)
  PackWeightsFn pack_weights;  // the weight layout
  std::int32_t mr, nb;         // tile: pixels × 16-channel blocks
  PadRowsFn pad_rows;          // from the element type
  RunRowsFn run_rows;          // from the element type, tile and microkernel
};

// A row from its description: T is the scratch element (sizeof(T) the element size), MR × NB the
// tile, Microkernel the ISA TU's entry point. The tile loop is instantiated here, so it calls the
// microkernel directly; the only indirect call is one per conv2d_pad/conv2d_rows call.
template <typename T, std::int32_t MR, std::int32_t NB, Ukernel<T> Microkernel>
constexpr Conv2dVariant make_variant(Isa isa, bool (*available)() noexcept, Pick pick,
                                     std::int32_t input_offset, PackWeightsFn pack) noexcept {
  static_assert(MR >= 1 && NB >= 1);
  return {isa,  available, pick, sizeof(T),     input_offset,
          pack, MR,        NB,   &pad_input<T>, &run_tiles<T, MR, NB, Microkernel>};
}

// The family's table, best first: supported_isas() lists the available rows in this order.
// Defined in the family folder's conv2d.cpp.
std::span<const Conv2dVariant> conv2d_variants() noexcept;

}  // namespace edgegrasp::int8::kernels::detail
