// NEON CONV2D: packing, input padding and the tile loop (baseline -march); the microkernels are
// in conv2d_neon.cpp and, on aarch64, conv2d_dotprod.cpp (used only when HWCAP has ASIMDDP).
#include "edgegrasp/edge_fw/kernels/conv2d.hpp"

#if defined(__aarch64__)
#include <asm/hwcap.h>
#include <sys/auxv.h>
#endif

#include "../packed_conv2d.hpp"
#include "conv2d_isa.hpp"

namespace edgegrasp::edge_fw::kernels {
namespace {

using detail::PackedLayout;
using detail::sz;

// NEON multiplies signed int8/int16 directly: the input enters unshifted.
constexpr std::int32_t kInputOffset = 0;

bool has_dotprod() noexcept {
#if defined(__aarch64__)
  return (getauxval(AT_HWCAP) & HWCAP_ASIMDDP) != 0;
#else
  return false;
#endif
}

std::size_t elem_bytes(Isa isa) noexcept {
  return isa == Isa::kNeonDotprod || isa == Isa::kNeonMull ? 1 : 2;
}

}  // namespace

std::vector<Isa> supported_isas() {
  std::vector<Isa> isas;
  if (has_dotprod()) isas.push_back(Isa::kNeonDotprod);
  isas.push_back(Isa::kNeon);
  isas.push_back(Isa::kNeonMull);  // listed (so every test covers it), never best_isa()
  return isas;
}

Isa best_isa() {
  return has_dotprod() ? Isa::kNeonDotprod : Isa::kNeon;
}

std::size_t conv2d_packed_bytes(const Conv2dParams& p, Isa isa) noexcept {
  const PackedLayout l = detail::make_layout(p, elem_bytes(isa));
  return l.quant_bytes + l.weight_bytes;
}

void conv2d_pack(const Conv2dParams& p, const Conv2dWeights& w, Isa isa,
                 std::span<std::byte> packed) noexcept {
  const PackedLayout l = detail::make_layout(p, elem_bytes(isa));
  detail::write_quant(p, l, w, kInputOffset, packed.data());
  std::byte* dst = packed.data() + l.quant_bytes;
  const std::int32_t blocks = l.oc_pad / detail::kOcBlock;
  if (isa == Isa::kNeonDotprod) {
    // [block][k / 4][16 channels][4], as the x86 VNNI layout.
    detail::pack_k_groups<std::int8_t, 4>(p, l, w, dst);
    return;
  }
  if (isa == Isa::kNeonMull) {
    // [block][k / 4][4 channel groups][pair k, k+1 | pair k+2, k+3][4 channels][2], int8.
    auto* out = detail::as<std::int8_t>(dst);
    for (std::int32_t b = 0; b < blocks; ++b) {
      for (std::int32_t g = 0; g < l.k_total / 4; ++g) {
        for (std::int32_t cg = 0; cg < 4; ++cg) {
          for (std::int32_t half = 0; half < 2; ++half) {
            for (std::int32_t c = 0; c < 4; ++c) {
              for (std::int32_t t = 0; t < 2; ++t) {
                *out++ = static_cast<std::int8_t>(
                    detail::weight_at(p, l, w, b * 16 + cg * 4 + c, 4 * g + 2 * half + t));
              }
            }
          }
        }
      }
    }
    return;
  }
  // Plain NEON: [block][k][16 channels] as int16.
  detail::pack_k_groups<std::int16_t, 1>(p, l, w, dst);
}

std::size_t conv2d_scratch_bytes(const Conv2dParams& p, Isa isa) noexcept {
  const PackedLayout l = detail::make_layout(p, elem_bytes(isa));
  return sz(l.padded_h) * sz(l.padded_w) * sz(l.ic_pad) * elem_bytes(isa);
}

void conv2d_pad(const Conv2dParams& p, Isa isa, std::span<const std::int8_t> in,
                std::span<std::byte> scratch, std::int32_t row_begin,
                std::int32_t row_end) noexcept {
  const PackedLayout l = detail::make_layout(p, elem_bytes(isa));
  if (isa == Isa::kNeonDotprod || isa == Isa::kNeonMull) {
    detail::pad_input(p, l, in, kInputOffset, detail::as<std::int8_t>(scratch.data()), row_begin,
                      row_end);
    return;
  }
  detail::pad_input(p, l, in, kInputOffset, detail::as<std::int16_t>(scratch.data()), row_begin,
                    row_end);
}

void conv2d_rows(const Conv2dParams& p, Isa isa, std::span<const std::byte> packed,
                 std::span<const std::byte> scratch, std::span<std::int8_t> out,
                 std::int32_t out_row_begin, std::int32_t out_row_end) noexcept {
  const PackedLayout l = detail::make_layout(p, elem_bytes(isa));
#if defined(__aarch64__)
  if (isa == Isa::kNeonDotprod) {
    detail::run_tiles(p, l, packed.data(), detail::as<std::int8_t>(scratch.data()), out.data(),
                      neon::kDotMr, neon::kDotNb, 1, neon::ukernel_dotprod, out_row_begin,
                      out_row_end);
    return;
  }
#endif
  if (isa == Isa::kNeonMull) {
    detail::run_tiles(p, l, packed.data(), detail::as<std::int8_t>(scratch.data()), out.data(),
                      neon::kMullMr, neon::kMullNb, 1, neon::ukernel_mull, out_row_begin,
                      out_row_end);
    return;
  }
  detail::run_tiles(p, l, packed.data(), detail::as<std::int16_t>(scratch.data()), out.data(),
                    neon::kNeonMr, neon::kNeonNb, 2, neon::ukernel_neon, out_row_begin,
                    out_row_end);
}

}  // namespace edgegrasp::edge_fw::kernels
