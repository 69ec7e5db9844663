// The CONV2D entry points that are the same for every kernel family: ISA names, the padded row
// count and the one-shot conv2d() (pad every row, then every output row). Each family's
// conv2d.cpp (x86/, neon/) has the packing, padding and tile loop.
#include "edgegrasp/edge_fw/kernels/conv2d.hpp"

namespace edgegrasp::edge_fw::kernels {

std::string_view isa_name(Isa isa) noexcept {
  switch (isa) {
    case Isa::kX86Avx2:
      return "x86-avx2";
    case Isa::kX86Avx512Vnni:
      return "x86-avx512vnni";
    case Isa::kNeon:
      return "neon";
    case Isa::kNeonDotprod:
      return "neon-dotprod";
    case Isa::kNeonMull:
      return "neon-mull";
  }
  return "unknown";
}

std::int32_t conv2d_padded_rows(const Conv2dParams& p) noexcept {
  return p.in_h + p.pad_top + p.pad_bottom;
}

void conv2d(const Conv2dParams& p, Isa isa, std::span<const std::byte> packed,
            std::span<const std::int8_t> in, std::span<std::int8_t> out,
            std::span<std::byte> scratch) noexcept {
  conv2d_pad(p, isa, in, scratch, 0, conv2d_padded_rows(p));
  conv2d_rows(p, isa, packed, scratch, out, 0, conv2d_out_h(p));
}

}  // namespace edgegrasp::edge_fw::kernels
