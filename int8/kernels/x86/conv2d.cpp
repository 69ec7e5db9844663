// The x86-64 rows of the CONV2D table (conv2d_variant.hpp), best first, and the CPUID checks that
// gate them. This TU and the entry points are compiled for the baseline ISA; each microkernel
// (conv2d_avx512vnni.cpp, conv2d_avx2.cpp) is reached only when its row's check passed.
#include "../conv2d_variant.hpp"
#include "conv2d_isa.hpp"

namespace edgegrasp::int8::kernels::detail {
namespace {

// The input enters as x + 128: uint8 for vpdpbusd's unsigned operand, int16 for vpmaddwd.
constexpr std::int32_t kInputOffset = 128;

bool has_avx2() noexcept {
  return __builtin_cpu_supports("avx2") != 0;
}
bool has_vnni() noexcept {
  return __builtin_cpu_supports("avx512f") != 0 && __builtin_cpu_supports("avx512bw") != 0 &&
         __builtin_cpu_supports("avx512vl") != 0 && __builtin_cpu_supports("avx512vnni") != 0;
}

constexpr Conv2dVariant kVariants[] = {
    // vpdpbusd, uint8 input × int8 weights [block][k / 4][16 channels][4].
    make_variant<std::uint8_t, x86::kVnniMr, x86::kVnniNb, x86::ukernel_avx512vnni>(
        Isa::kX86Avx512Vnni, has_vnni, Pick::kMayBeBest, kInputOffset,
        pack_k_groups<std::int8_t, 4>),
    // vpmaddwd, int16 input × int16 weights [block][k / 2][16 channels][2].
    make_variant<std::int16_t, x86::kAvx2Mr, x86::kAvx2Nb, x86::ukernel_avx2>(
        Isa::kX86Avx2, has_avx2, Pick::kMayBeBest, kInputOffset, pack_k_groups<std::int16_t, 2>),
};

}  // namespace

std::span<const Conv2dVariant> conv2d_variants() noexcept {
  return kVariants;
}

}  // namespace edgegrasp::int8::kernels::detail
