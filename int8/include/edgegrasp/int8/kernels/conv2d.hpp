#pragma once
// The optimized CONV2D: same results as reference::conv2d, bit for bit, on every Isa.
// Weights are packed once (at model load) into an Isa-specific layout that also holds the
// zero-point-corrected bias and the requantization parameters; per frame only scratch is used.

#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>
#include <vector>

#include "edgegrasp/int8/kernels/add_params.hpp"
#include "edgegrasp/int8/kernels/conv2d_params.hpp"
#include "edgegrasp/int8/kernels/kernel_config.hpp"

namespace edgegrasp::int8::kernels {

// Buffers handed to the kernels must be aligned to this (packed weights and scratch).
inline constexpr std::size_t kKernelAlignment = 64;

// Every Isa of this target's family that the running CPU supports, best first.
std::vector<Isa> supported_isas();
// The best supported Isa (what the model runner uses).
Isa best_isa();
std::string_view isa_name(Isa isa) noexcept;

// Bytes of packed weights for p on isa. Precondition: conv2d_is_valid(p, w).
std::size_t conv2d_packed_bytes(const Conv2dParams& p, Isa isa) noexcept;
// Fills `packed` (conv2d_packed_bytes long, kKernelAlignment-aligned).
void conv2d_pack(const Conv2dParams& p, const Conv2dWeights& w, Isa isa,
                 std::span<std::byte> packed) noexcept;
// Bytes of per-call scratch (the zero-point-padded input in the Isa's element type).
std::size_t conv2d_scratch_bytes(const Conv2dParams& p, Isa isa) noexcept;
// Runs the convolution. `packed` from conv2d_pack with the same p and isa; scratch aligned.
void conv2d(const Conv2dParams& p, Isa isa, std::span<const std::byte> packed,
            std::span<const std::int8_t> in, std::span<std::int8_t> out,
            std::span<std::byte> scratch) noexcept;

// The same convolution in two phases, for worker threads: conv2d() is conv2d_pad over rows
// [0, conv2d_padded_rows(p)) then conv2d_rows over [0, conv2d_out_h(p)). Calls on disjoint row
// ranges write disjoint memory; the padded rows a conv2d_rows call reads must be filled before it
// starts.
std::int32_t conv2d_padded_rows(const Conv2dParams& p) noexcept;
// The padded rows conv2d_rows reads for output rows [out_row_begin, out_row_end):
// [out_row_begin·stride_h, (out_row_end − 1)·stride_h + k_h), empty for no rows. A worker with a
// scratch of its own pads just these and runs its rows with no barrier in between (the rows two
// workers share, k_h − stride_h at each boundary, are padded in both scratches).
struct RowRange {
  std::int32_t begin, end;
};
RowRange conv2d_rows_input(const Conv2dParams& p, std::int32_t out_row_begin,
                           std::int32_t out_row_end) noexcept;
void conv2d_pad(const Conv2dParams& p, Isa isa, std::span<const std::int8_t> in,
                std::span<std::byte> scratch, std::int32_t row_begin,
                std::int32_t row_end) noexcept;
void conv2d_rows(const Conv2dParams& p, Isa isa, std::span<const std::byte> packed,
                 std::span<const std::byte> scratch, std::span<std::int8_t> out,
                 std::int32_t out_row_begin, std::int32_t out_row_end) noexcept;

// A CONV2D whose output only a residual ADD reads, run as one step: out = ADD(conv(in), other)
// when conv_is_in1, else ADD(other, conv(in)), bit-identical to conv2d() then add() (the tile loop
// applies add() to each output row as soon as it is stored, in cache), and the conv's own output
// tensor is never written. `other` and `out` have conv2d_out_elements(p) elements and must not
// overlap each other, `in` or scratch; add_is_valid(params). The two-phase form as above:
// conv2d_pad, then conv2d_rows_add on disjoint row ranges.
struct FusedAdd {
  AddParams params;
  bool conv_is_in1 = true;
};
void conv2d_add(const Conv2dParams& p, Isa isa, std::span<const std::byte> packed,
                std::span<const std::int8_t> in, const FusedAdd& add,
                std::span<const std::int8_t> other, std::span<std::int8_t> out,
                std::span<std::byte> scratch) noexcept;
void conv2d_rows_add(const Conv2dParams& p, Isa isa, std::span<const std::byte> packed,
                     std::span<const std::byte> scratch, const FusedAdd& add,
                     std::span<const std::int8_t> other, std::span<std::int8_t> out,
                     std::int32_t out_row_begin, std::int32_t out_row_end) noexcept;

}  // namespace edgegrasp::int8::kernels
