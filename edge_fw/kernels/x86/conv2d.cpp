// x86-64 CONV2D: packing, input padding and the tile loop, compiled for the baseline ISA; the
// microkernels live in conv2d_avx2.cpp and conv2d_avx512vnni.cpp and are called only after CPUID
// says the CPU has their instructions.
#include "edgegrasp/edge_fw/kernels/conv2d.hpp"

#include "../packed_conv2d.hpp"
#include "conv2d_isa.hpp"

namespace edgegrasp::edge_fw::kernels {
namespace {

using detail::PackedLayout;
using detail::sz;

// The input enters as x + 128: uint8 for vpdpbusd's unsigned operand, int16 for vpmaddwd.
constexpr std::int32_t kInputOffset = 128;

bool has_avx2() noexcept {
  return __builtin_cpu_supports("avx2") != 0;
}
bool has_vnni() noexcept {
  return __builtin_cpu_supports("avx512f") != 0 && __builtin_cpu_supports("avx512bw") != 0 &&
         __builtin_cpu_supports("avx512vl") != 0 && __builtin_cpu_supports("avx512vnni") != 0;
}

std::size_t weight_elem_bytes(Isa isa) noexcept {
  return isa == Isa::kX86Avx2 ? 2 : 1;
}

}  // namespace

std::vector<Isa> supported_isas() {
  std::vector<Isa> isas;
  if (has_vnni()) isas.push_back(Isa::kX86Avx512Vnni);
  if (has_avx2()) isas.push_back(Isa::kX86Avx2);
  return isas;
}

Isa best_isa() {
  return has_vnni() ? Isa::kX86Avx512Vnni : Isa::kX86Avx2;
}

std::size_t conv2d_packed_bytes(const Conv2dParams& p, Isa isa) noexcept {
  const PackedLayout l = detail::make_layout(p, weight_elem_bytes(isa));
  return l.quant_bytes + l.weight_bytes;
}

void conv2d_pack(const Conv2dParams& p, const Conv2dWeights& w, Isa isa,
                 std::span<std::byte> packed) noexcept {
  const PackedLayout l = detail::make_layout(p, weight_elem_bytes(isa));
  detail::write_quant(p, l, w, kInputOffset, packed.data());
  std::byte* dst = packed.data() + l.quant_bytes;
  if (isa == Isa::kX86Avx512Vnni) {
    detail::pack_k_groups<std::int8_t, 4>(p, l, w, dst);  // [block][k / 4][16 channels][4]
  } else {
    detail::pack_k_groups<std::int16_t, 2>(p, l, w, dst);  // AVX2: [block][k / 2][16][2] int16
  }
}

std::size_t conv2d_scratch_bytes(const Conv2dParams& p, Isa isa) noexcept {
  const PackedLayout l = detail::make_layout(p, weight_elem_bytes(isa));
  return sz(l.padded_h) * sz(l.padded_w) * sz(l.ic_pad) * weight_elem_bytes(isa);
}

void conv2d_pad(const Conv2dParams& p, Isa isa, std::span<const std::int8_t> in,
                std::span<std::byte> scratch, std::int32_t row_begin,
                std::int32_t row_end) noexcept {
  const PackedLayout l = detail::make_layout(p, weight_elem_bytes(isa));
  if (isa == Isa::kX86Avx512Vnni) {
    detail::pad_input(p, l, in, kInputOffset, detail::as<std::uint8_t>(scratch.data()), row_begin,
                      row_end);
    return;
  }
  detail::pad_input(p, l, in, kInputOffset, detail::as<std::int16_t>(scratch.data()), row_begin,
                    row_end);
}

void conv2d_rows(const Conv2dParams& p, Isa isa, std::span<const std::byte> packed,
                 std::span<const std::byte> scratch, std::span<std::int8_t> out,
                 std::int32_t out_row_begin, std::int32_t out_row_end) noexcept {
  const PackedLayout l = detail::make_layout(p, weight_elem_bytes(isa));
  if (isa == Isa::kX86Avx512Vnni) {
    detail::run_tiles(p, l, packed.data(), detail::as<std::uint8_t>(scratch.data()), out.data(),
                      x86::kVnniMr, x86::kVnniNb, 1, x86::ukernel_avx512vnni, out_row_begin,
                      out_row_end);
    return;
  }
  detail::run_tiles(p, l, packed.data(), detail::as<std::int16_t>(scratch.data()), out.data(),
                    x86::kAvx2Mr, x86::kAvx2Nb, 2, x86::ukernel_avx2, out_row_begin, out_row_end);
}

}  // namespace edgegrasp::edge_fw::kernels
