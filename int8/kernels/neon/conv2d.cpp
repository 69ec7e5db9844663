// The NEON rows of the CONV2D table (conv2d_variant.hpp), best first, the HWCAP check that gates
// sdot and the neon-mull weight packer. This TU and the entry points are compiled for the baseline
// -march; conv2d_dotprod.cpp (aarch64 only) is reached only when HWCAP reports ASIMDDP.
#include "../conv2d_variant.hpp"
#include "conv2d_isa.hpp"

#if defined(EDGEGRASP_KERNELS_NEON_DOTPROD)  // from kernel_config.hpp
#include <asm/hwcap.h>
#include <sys/auxv.h>
#endif

namespace edgegrasp::int8::kernels::detail {
namespace {

// NEON multiplies signed int8/int16 directly: the input enters unshifted.
constexpr std::int32_t kInputOffset = 0;

bool always() noexcept {
  return true;
}

#if defined(EDGEGRASP_KERNELS_NEON_DOTPROD)
bool has_dotprod() noexcept {
  return (getauxval(AT_HWCAP) & HWCAP_ASIMDDP) != 0;
}
#endif

// neon-mull: [block][k / 4][4 channel groups][pair k, k+1 | pair k+2, k+3][4 channels][2], int8.
void pack_mull(const Conv2dParams& p, const PackedLayout& l, const Conv2dWeights& w,
               std::byte* dst) noexcept {
  auto* out = as<std::int8_t>(dst);
  const std::int32_t blocks = l.oc_pad / kOcBlock;
  for (std::int32_t b = 0; b < blocks; ++b) {
    for (std::int32_t g = 0; g < l.k_total / 4; ++g) {
      for (std::int32_t cg = 0; cg < 4; ++cg) {
        for (std::int32_t half = 0; half < 2; ++half) {
          for (std::int32_t c = 0; c < 4; ++c) {
            for (std::int32_t t = 0; t < 2; ++t) {
              *out++ = static_cast<std::int8_t>(
                  weight_at(p, l, w, b * 16 + cg * 4 + c, 4 * g + 2 * half + t));
            }
          }
        }
      }
    }
  }
}

constexpr Conv2dVariant kVariants[] = {
#if defined(EDGEGRASP_KERNELS_NEON_DOTPROD)
    // sdot, int8 × int8 weights [block][k / 4][16 channels][4] (the x86 VNNI layout).
    make_variant<std::int8_t, neon::kDotMr, neon::kDotNb, neon::ukernel_dotprod>(
        Isa::kNeonDotprod, has_dotprod, Pick::kMayBeBest, kInputOffset,
        pack_k_groups<std::int8_t, 4>),
#endif
    // vmlal_n_s16, int16 × int16 weights [block][k][16 channels].
    make_variant<std::int16_t, neon::kNeonMr, neon::kNeonNb, neon::ukernel_neon>(
        Isa::kNeon, always, Pick::kMayBeBest, kInputOffset, pack_k_groups<std::int16_t, 1>),
    // vmull_s8 + vmlal_s8 pairs, vpadalq_s16; its speed is unmeasured (qemu is no timing tool).
    make_variant<std::int8_t, neon::kMullMr, neon::kMullNb, neon::ukernel_mull>(
        Isa::kNeonMull, always, Pick::kNeverBest, kInputOffset, pack_mull),
};

}  // namespace

std::span<const Conv2dVariant> conv2d_variants() noexcept {
  return kVariants;
}

}  // namespace edgegrasp::int8::kernels::detail
