#pragma once
// Private to the microkernel TUs: the pixel × block dispatch and the epilogue walk every
// microkernel shares. Internal linkage on purpose (as requantize_neon.hpp): each TU gets its own
// copy compiled for its own flags, so the linker can never hand one TU's copy to another.

#include <cstdint>

#include "ukernel_args.hpp"

namespace edgegrasp::int8::kernels::detail {
namespace {

template <int P, int NB, typename Tile>
inline void dispatch_blocks(std::int32_t blocks, const Tile& tile) noexcept {
  if constexpr (NB > 1) {
    if (blocks != NB) {
      dispatch_blocks<P, NB - 1>(blocks, tile);
      return;
    }
  }
  tile.template operator()<P, NB>();
}

// Runs tile.operator()<P, B>() for P = pixels (1 … MR) and B = blocks (1 … NB), the sizes the tile
// loop passes; any other value runs the 1-pixel or 1-block tile.
template <int MR, int NB, typename Tile>
inline void dispatch_tile(std::int32_t pixels, std::int32_t blocks, const Tile& tile) noexcept {
  static_assert(MR >= 1 && NB >= 1);
  if constexpr (MR > 1) {
    if (pixels != MR) {
      dispatch_tile<MR - 1, NB>(pixels, blocks, tile);
      return;
    }
  }
  dispatch_blocks<MR, NB>(blocks, tile);
}

// The epilogue walk: store16(m, n, dst, valid) requantizes block n (channels 16·n … 16·n + 15 of
// the tile) of pixel m and stores its first min(valid, 16) channels at dst. valid ≥ 1 for every
// block of the tile (the tile loop passes no empty block).
template <int MR, int NB, typename T, typename Store16>
inline void store_tile(const UkernelArgs<T>& a, const Store16& store16) noexcept {
  for (int n = 0; n < NB; ++n) {
    const std::int32_t valid = a.oc_valid - 16 * n;
    for (int m = 0; m < MR; ++m) store16(m, n, a.out + m * a.out_pixel_step + 16 * n, valid);
  }
}

}  // namespace
}  // namespace edgegrasp::int8::kernels::detail
