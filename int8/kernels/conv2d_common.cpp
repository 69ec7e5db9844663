// The CONV2D entry points of conv2d.hpp, the same for every kernel family: each looks its Isa up
// in the family's table (conv2d_variants(), in x86/ or neon/) and runs that row's packer, element
// type and tile loop. Also the ISA names, the padded row count, the one-shot conv2d() and the
// CONV2D + ADD pair (conv2d_add, conv2d_rows_add), whose ADD the tile loop runs per finished row.
#include "edgegrasp/int8/kernels/conv2d.hpp"

#include "conv2d_variant.hpp"

namespace edgegrasp::int8::kernels {
namespace {

using detail::Conv2dVariant;
using detail::PackedLayout;
using detail::Pick;
using detail::sz;

// The family's baseline: its last row that best_isa() may pick (x86-avx2, neon).
const Conv2dVariant& baseline(std::span<const Conv2dVariant> table) noexcept {
  for (auto it = table.rbegin(); it != table.rend(); ++it) {
    if (it->pick == Pick::kMayBeBest) return *it;
  }
  return table.back();
}

// Precondition: isa is one of supported_isas(); anything else gets the baseline, as the
// families' fall-through branches did.
const Conv2dVariant& variant(Isa isa) noexcept {
  const std::span<const Conv2dVariant> table = detail::conv2d_variants();
  for (const Conv2dVariant& v : table) {
    if (v.isa == isa) return v;
  }
  return baseline(table);
}

PackedLayout layout(const Conv2dParams& p, const Conv2dVariant& v) noexcept {
  return detail::make_layout(p, v.elem_bytes);
}

}  // namespace

std::vector<Isa> supported_isas() {
  std::vector<Isa> isas;
  for (const Conv2dVariant& v : detail::conv2d_variants()) {
    if (v.available()) isas.push_back(v.isa);
  }
  return isas;
}

Isa best_isa() {
  const std::span<const Conv2dVariant> table = detail::conv2d_variants();
  for (const Conv2dVariant& v : table) {
    if (v.pick == Pick::kMayBeBest && v.available()) return v.isa;
  }
  return baseline(table).isa;
}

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

std::size_t conv2d_packed_bytes(const Conv2dParams& p, Isa isa) noexcept {
  const PackedLayout l = layout(p, variant(isa));
  return l.quant_bytes + l.weight_bytes;
}

void conv2d_pack(const Conv2dParams& p, const Conv2dWeights& w, Isa isa,
                 std::span<std::byte> packed) noexcept {
  const Conv2dVariant& v = variant(isa);
  const PackedLayout l = layout(p, v);
  detail::write_quant(p, l, w, v.input_offset, packed.data());
  v.pack_weights(p, l, w, packed.data() + l.quant_bytes);
}

std::size_t conv2d_scratch_bytes(const Conv2dParams& p, Isa isa) noexcept {
  const Conv2dVariant& v = variant(isa);
  const PackedLayout l = layout(p, v);
  return sz(l.padded_h) * sz(l.padded_w) * sz(l.ic_pad) * v.elem_bytes;
}

std::int32_t conv2d_padded_rows(const Conv2dParams& p) noexcept {
  return p.in_h + p.pad_top + p.pad_bottom;
}

RowRange conv2d_rows_input(const Conv2dParams& p, std::int32_t out_row_begin,
                           std::int32_t out_row_end) noexcept {
  if (out_row_begin >= out_row_end) return {0, 0};
  return {out_row_begin * p.stride_h, (out_row_end - 1) * p.stride_h + p.k_h};
}

void conv2d_pad(const Conv2dParams& p, Isa isa, std::span<const std::int8_t> in,
                std::span<std::byte> scratch, std::int32_t row_begin,
                std::int32_t row_end) noexcept {
  const Conv2dVariant& v = variant(isa);
  v.pad_rows(p, layout(p, v), in, v.input_offset, scratch.data(), row_begin, row_end);
}

void conv2d_rows(const Conv2dParams& p, Isa isa, std::span<const std::byte> packed,
                 std::span<const std::byte> scratch, std::span<std::int8_t> out,
                 std::int32_t out_row_begin, std::int32_t out_row_end) noexcept {
  const Conv2dVariant& v = variant(isa);
  v.run_rows(p, layout(p, v), packed.data(), scratch.data(), out.data(), out_row_begin, out_row_end,
             nullptr);
}

void conv2d_rows_add(const Conv2dParams& p, Isa isa, std::span<const std::byte> packed,
                     std::span<const std::byte> scratch, const FusedAdd& add,
                     std::span<const std::int8_t> other, std::span<std::int8_t> out,
                     std::int32_t out_row_begin, std::int32_t out_row_end) noexcept {
  const Conv2dVariant& v = variant(isa);
  const detail::RowAdd fused{&add.params, other.data(), add.conv_is_in1, isa};
  v.run_rows(p, layout(p, v), packed.data(), scratch.data(), out.data(), out_row_begin, out_row_end,
             &fused);
}

void conv2d(const Conv2dParams& p, Isa isa, std::span<const std::byte> packed,
            std::span<const std::int8_t> in, std::span<std::int8_t> out,
            std::span<std::byte> scratch) noexcept {
  conv2d_pad(p, isa, in, scratch, 0, conv2d_padded_rows(p));
  conv2d_rows(p, isa, packed, scratch, out, 0, conv2d_out_h(p));
}

void conv2d_add(const Conv2dParams& p, Isa isa, std::span<const std::byte> packed,
                std::span<const std::int8_t> in, const FusedAdd& add,
                std::span<const std::int8_t> other, std::span<std::int8_t> out,
                std::span<std::byte> scratch) noexcept {
  conv2d_pad(p, isa, in, scratch, 0, conv2d_padded_rows(p));
  conv2d_rows_add(p, isa, packed, scratch, add, other, out, 0, conv2d_out_h(p));
}

}  // namespace edgegrasp::int8::kernels
