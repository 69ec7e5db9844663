#pragma once
// The one place that picks the optimized kernel family from the compiler's feature macros.
// Within a family the variant is chosen at run time (Isa below): on aarch64 from HWCAP (sdot
// exists from ARMv8.2 on; a Cortex-A53/A72 lacks it), on x86-64 from CPUID.

#if defined(__aarch64__) && defined(__ARM_NEON)
#define EDGEGRASP_KERNELS_NEON 1
#define EDGEGRASP_KERNELS_NEON_DOTPROD 1  // built in its own TU with -march=armv8.2-a+dotprod
#elif defined(__ARM_NEON)
#define EDGEGRASP_KERNELS_NEON 1  // armv7 NEON: vmlal_s16
#elif defined(__x86_64__)
#define EDGEGRASP_KERNELS_X86 1  // AVX2 and AVX-512 VNNI TUs, each with its own flags
#else
#error "int8 kernels: no optimized family for this target (add one or a portable fallback)"
#endif

#include <cstdint>

namespace edgegrasp::int8::kernels {

// An instruction-set variant of the optimized CONV2D. Packed weights are specific to one.
enum class Isa : std::uint8_t {
  kX86Avx2,        // vpmaddwd on int16, 16 MACs an instruction
  kX86Avx512Vnni,  // vpdpbusd on uint8 × int8, 64 MACs an instruction
  kNeon,           // vmlal_s16 (armv7 and aarch64)
  kNeonDotprod,    // sdot (aarch64 with ASIMDDP)
  kNeonMull,       // vmull_s8 + vmlal_s8 pairs, vpadalq_s16 (armv7 and aarch64; not the default:
                   // its speed is unmeasured, qemu being no timing tool)
};

}  // namespace edgegrasp::int8::kernels
