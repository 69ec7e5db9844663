#pragma once
// Private to the optimized kernels: the packed-weight layout and the input padding shared by the
// x86 and NEON families.
//
// Packed buffer (all offsets multiples of 64):
//   int32 bias_eff[oc_pad]   bias − (in_zp + input_offset)·Σw   (wrapping; see below)
//   int32 mult[oc_pad], exponent[oc_pad] (= −shift), neg_mult[oc_pad], neg_exponent[oc_pad]
//   weights, per block of 16 output channels, Isa-specific order and element type
// with oc_pad = out_ch rounded up to 16 (pad channels: zero weights, m = 2^30, e = 0) and the
// reduction axis k = (filter_y·k_w + filter_x)·ic_pad + in_ch, ic_pad = in_ch rounded up to 4
// (pad input channels: zero weights).
//
// Scratch: the input with its border padded and each pixel's channels padded to ic_pad, every
// element stored as x + input_offset (x86: +128, so uint8 for vpdpbusd; NEON: +0). A padding tap
// holds in_zp + input_offset and so contributes (in_zp + off − in_zp − off)·w = 0. The kernels sum
// Σ (x + off)·w and the bias absorbs −(in_zp + off)·Σw. All in wrapping int32: the exact result
// fits int32 (section 1's budget), so modular arithmetic gives it exactly.

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <span>

#include "edgegrasp/int8/kernels/add.hpp"
#include "edgegrasp/int8/kernels/conv2d_params.hpp"
#include "ukernel_args.hpp"

namespace edgegrasp::int8::kernels::detail {

inline constexpr std::int32_t kOcBlock = 16;

constexpr std::int32_t round_up(std::int32_t v, std::int32_t m) noexcept {
  return (v + m - 1) / m * m;
}
constexpr std::size_t sz(std::int32_t v) noexcept {
  return static_cast<std::size_t>(v);
}

struct PackedLayout {
  std::int32_t oc_pad;
  std::int32_t ic_pad;
  std::int32_t k_total;  // k_h·k_w·ic_pad
  std::int32_t padded_h, padded_w;
  std::size_t quant_bytes;   // 5 arrays of oc_pad int32
  std::size_t weight_bytes;  // oc_pad·k_total·element size
};

inline PackedLayout make_layout(const Conv2dParams& p, std::size_t weight_elem_bytes) noexcept {
  PackedLayout l{};
  l.oc_pad = round_up(p.out_ch, kOcBlock);
  l.ic_pad = round_up(p.in_ch, 4);
  l.k_total = p.k_h * p.k_w * l.ic_pad;
  l.padded_h = p.in_h + p.pad_top + p.pad_bottom;
  l.padded_w = p.in_w + p.pad_left + p.pad_right;
  l.quant_bytes = 5 * sz(l.oc_pad) * sizeof(std::int32_t);
  l.weight_bytes = sz(l.oc_pad) * sz(l.k_total) * weight_elem_bytes;
  return l;
}

template <typename T>
T* as(std::byte* p) noexcept {
  return static_cast<T*>(static_cast<void*>(p));
}
template <typename T>
const T* as(const std::byte* p) noexcept {
  return static_cast<const T*>(static_cast<const void*>(p));
}

inline QuantArrays quant_arrays(const PackedLayout& l, const std::byte* packed) noexcept {
  const auto* base = as<std::int32_t>(packed);
  const std::size_t n = sz(l.oc_pad);
  return {base, base + n, base + 2 * n, base + 3 * n, base + 4 * n};
}

// The weight of output channel oc at reduction index k (0 for padded channels).
inline std::int32_t weight_at(const Conv2dParams& p, const PackedLayout& l, const Conv2dWeights& w,
                              std::int32_t oc, std::int32_t k) noexcept {
  if (oc >= p.out_ch) return 0;
  const std::int32_t ic = k % l.ic_pad;
  if (ic >= p.in_ch) return 0;
  const std::int32_t tap = k / l.ic_pad;  // filter_y·k_w + filter_x
  return w.weights[(sz(oc) * sz(p.k_h * p.k_w) + sz(tap)) * sz(p.in_ch) + sz(ic)];
}

// The weights as [block][k / G][kOcBlock channels][G] of T: G consecutive reduction indices of
// one channel side by side (G = 4 int8 for VNNI and SDOT, 2 int16 for vpmaddwd, 1 int16 for plain
// NEON). l.k_total is a multiple of 4, so every G here divides it.
template <typename T, std::int32_t G>
void pack_k_groups(const Conv2dParams& p, const PackedLayout& l, const Conv2dWeights& w,
                   std::byte* dst) noexcept {
  auto* out = as<T>(dst);
  const std::int32_t blocks = l.oc_pad / kOcBlock;
  for (std::int32_t b = 0; b < blocks; ++b) {
    for (std::int32_t g = 0; g < l.k_total / G; ++g) {
      for (std::int32_t j = 0; j < kOcBlock; ++j) {
        for (std::int32_t t = 0; t < G; ++t) {
          *out++ = static_cast<T>(weight_at(p, l, w, b * kOcBlock + j, G * g + t));
        }
      }
    }
  }
}

inline void write_quant(const Conv2dParams& p, const PackedLayout& l, const Conv2dWeights& w,
                        std::int32_t input_offset, std::byte* packed) noexcept {
  auto* base = as<std::int32_t>(packed);
  const std::size_t n = sz(l.oc_pad);
  for (std::int32_t oc = 0; oc < l.oc_pad; ++oc) {
    const std::size_t i = sz(oc);
    if (oc >= p.out_ch) {
      base[i] = 0;
      base[n + i] = std::int32_t{1} << 30;
      base[2 * n + i] = 0;
      base[3 * n + i] = std::int32_t{1} << 30;
      base[4 * n + i] = 0;
      continue;
    }
    std::uint32_t wsum = 0;
    for (std::int32_t k = 0; k < l.k_total; ++k) {
      wsum += static_cast<std::uint32_t>(weight_at(p, l, w, oc, k));
    }
    const std::uint32_t zp = static_cast<std::uint32_t>(p.in_zp + input_offset);
    base[i] = static_cast<std::int32_t>(static_cast<std::uint32_t>(w.bias[i]) - zp * wsum);
    base[n + i] = w.multiplier[i];
    base[2 * n + i] = -w.shift[i];
    base[3 * n + i] = w.neg_multiplier[i];
    base[4 * n + i] = -w.neg_shift[i];
  }
}

// Copies padded rows [y_begin, y_end) of the input into scratch with the zero-point border and
// channel padding, each element as x + input_offset in T (uint8_t, int8_t or int16_t). Rows are
// independent, so worker threads may fill disjoint ranges.
template <typename T>
void pad_input(const Conv2dParams& p, const PackedLayout& l, std::span<const std::int8_t> in,
               std::int32_t input_offset, std::byte* scratch_bytes, std::int32_t y_begin,
               std::int32_t y_end) noexcept {
  T* const scratch = as<T>(scratch_bytes);
  const T fill = static_cast<T>(p.in_zp + input_offset);
  const std::size_t row = sz(l.padded_w) * sz(l.ic_pad);
  for (std::int32_t y = y_begin; y < y_end; ++y) {
    T* dst = scratch + sz(y) * row;
    const std::int32_t in_y = y - p.pad_top;
    if (in_y < 0 || in_y >= p.in_h) {
      for (std::size_t i = 0; i < row; ++i) dst[i] = fill;
      continue;
    }
    const auto fill_pixels = [&](T* px, std::int32_t count) {
      for (std::size_t i = 0; i < sz(count) * sz(l.ic_pad); ++i) px[i] = fill;
    };
    fill_pixels(dst, p.pad_left);
    T* body = dst + sz(p.pad_left) * sz(l.ic_pad);
    const std::int8_t* src = in.data() + sz(in_y) * sz(p.in_w) * sz(p.in_ch);
    if (l.ic_pad == p.in_ch) {
      // One contiguous run: a plain loop the compiler vectorizes (a copy when T is int8, off 0).
      const std::size_t n = sz(p.in_w) * sz(p.in_ch);
      for (std::size_t i = 0; i < n; ++i) body[i] = static_cast<T>(src[i] + input_offset);
    } else {
      for (std::int32_t x = 0; x < p.in_w; ++x) {
        T* px = body + sz(x) * sz(l.ic_pad);
        const std::int8_t* sp = src + sz(x) * sz(p.in_ch);
        std::int32_t c = 0;
        for (; c < p.in_ch; ++c) px[c] = static_cast<T>(sp[c] + input_offset);
        for (; c < l.ic_pad; ++c) px[c] = fill;
      }
    }
    fill_pixels(body + sz(p.in_w) * sz(l.ic_pad), p.pad_right);
  }
}

// The residual ADD fused into the tile loop's epilogue (conv2d_rows_add): once the microkernels
// have stored an output row, the family's ADD runs over it in place, with the other input's same
// row, while the row is still in L1. Exact by construction: the row holds the conv's int8 output,
// requantized as always, and add() is the standalone ADD's kernel, so the result is that of
// conv2d() then add(); only the ADD's output is ever written.
struct RowAdd {
  const AddParams* params;
  const std::int8_t* other;  // the ADD's other input, the conv output's shape and layout
  bool conv_is_in1;          // the conv's output is the ADD's x1 (else x2)
  Isa isa;
};

inline void add_row(const RowAdd& a, std::int8_t* row, std::size_t offset, std::size_t n) noexcept {
  const std::span<std::int8_t> conv{row, n};
  const std::span<const std::int8_t> other{a.other + offset, n};
  if (a.conv_is_in1) {
    add(*a.params, a.isa, conv, other, conv);
  } else {
    add(*a.params, a.isa, other, conv, conv);
  }
}

// The one tile loop: walks output rows [y_begin, y_end) in tiles of MR pixels × NB blocks,
// calling Microkernel(args, pixels, blocks) directly; pixels ≤ MR and blocks ≤ NB cover the tails.
// A tile never spans rows, so any split of the rows runs the very same microkernel calls
// (bit-identical output). With `fused` (may be null) each finished row gets the ADD (RowAdd).
template <typename T, std::int32_t MR, std::int32_t NB, Ukernel<T> Microkernel>
void run_tiles(const Conv2dParams& p, const PackedLayout& l, const std::byte* packed,
               const std::byte* scratch_bytes, std::int8_t* out, std::int32_t y_begin,
               std::int32_t y_end, const RowAdd* fused) noexcept {
  const T* const scratch = as<T>(scratch_bytes);
  const std::int32_t out_w = conv2d_out_w(p);
  const QuantArrays q = quant_arrays(l, packed);
  const std::byte* weights = packed + l.quant_bytes;
  const std::size_t block_bytes = sz(kOcBlock) * sz(l.k_total) * sizeof(T);
  const std::int32_t blocks_total = l.oc_pad / kOcBlock;
  UkernelArgs<T> a{};
  a.pixel_step = static_cast<std::ptrdiff_t>(p.stride_w) * l.ic_pad;
  a.row_step = static_cast<std::ptrdiff_t>(l.padded_w) * l.ic_pad;
  a.k_h = p.k_h;
  a.row_k = p.k_w * l.ic_pad;
  a.block_weight_bytes = block_bytes;
  a.out_pixel_step = p.out_ch;
  a.out_zp = p.out_zp;
  a.act_min = p.act_min;
  a.act_max = p.act_max;
  for (std::int32_t out_y = y_begin; out_y < y_end; ++out_y) {
    const T* row = scratch + sz(out_y * p.stride_h) * sz(l.padded_w) * sz(l.ic_pad);
    for (std::int32_t out_x = 0; out_x < out_w; out_x += MR) {
      const std::int32_t pixels = out_w - out_x < MR ? out_w - out_x : MR;
      for (std::int32_t b = 0; b < blocks_total; b += NB) {
        const std::int32_t blocks = blocks_total - b < NB ? blocks_total - b : NB;
        const std::int32_t oc0 = b * kOcBlock;
        a.in = row + sz(out_x) * sz(p.stride_w) * sz(l.ic_pad);
        a.weights = weights + sz(b) * block_bytes;
        a.quant = {q.bias + oc0, q.mult + oc0, q.exponent + oc0, q.neg_mult + oc0,
                   q.neg_exponent + oc0};
        a.out = out + (sz(out_y) * sz(out_w) + sz(out_x)) * sz(p.out_ch) + sz(oc0);
        const std::int32_t left = p.out_ch - oc0;
        a.oc_valid = left < blocks * kOcBlock ? left : blocks * kOcBlock;
        Microkernel(a, pixels, blocks);
      }
    }
    if (fused != nullptr) {
      const std::size_t row_elems = sz(out_w) * sz(p.out_ch);
      const std::size_t offset = sz(out_y) * row_elems;
      add_row(*fused, out + offset, offset, row_elems);
    }
  }
}

}  // namespace edgegrasp::int8::kernels::detail
