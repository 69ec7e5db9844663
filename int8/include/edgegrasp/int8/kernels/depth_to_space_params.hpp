#pragma once
// DEPTH_TO_SPACE (models/FORMAT.md section 1, format version 2): a pure permutation of int8
// values, [in_h][in_w][out_ch·block²] → [in_h·block][in_w·block][out_ch] (NHWC, batch 1).

#include <cstddef>
#include <cstdint>

namespace edgegrasp::int8::kernels {

inline constexpr std::int32_t kMaxDepthToSpaceBlock = 8;

struct DepthToSpaceParams {
  std::int32_t in_h = 0, in_w = 0;
  std::int32_t out_ch = 0;  // the input has out_ch·block² channels
  std::int32_t block = 2;   // 2 … kMaxDepthToSpaceBlock
};

// Sizes are bounded by the loader (1024 channels) and the runner (8192 × 8192 inputs), so these
// products fit size_t on 32-bit targets only with in_h·in_w·channels < 2^32: checked by
// depth_to_space_is_valid.
constexpr std::size_t depth_to_space_elements(const DepthToSpaceParams& p) noexcept {
  return static_cast<std::size_t>(p.in_h) * static_cast<std::size_t>(p.in_w) *
         static_cast<std::size_t>(p.out_ch) * static_cast<std::size_t>(p.block) *
         static_cast<std::size_t>(p.block);
}

constexpr bool depth_to_space_is_valid(const DepthToSpaceParams& p) noexcept {
  if (p.block < 2 || p.block > kMaxDepthToSpaceBlock) return false;
  if (p.in_h < 1 || p.in_w < 1 || p.out_ch < 1) return false;
  // Elements < 2^31 (well inside size_t everywhere, and the arena's int8 tensors).
  const std::uint64_t n = static_cast<std::uint64_t>(p.in_h) * static_cast<std::uint64_t>(p.in_w) *
                          static_cast<std::uint64_t>(p.out_ch) *
                          static_cast<std::uint64_t>(p.block * p.block);
  return n < (std::uint64_t{1} << 31);
}

}  // namespace edgegrasp::int8::kernels
