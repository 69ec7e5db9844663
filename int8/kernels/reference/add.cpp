#include "edgegrasp/int8/kernels/reference/add.hpp"

#include <cstddef>

namespace edgegrasp::int8::kernels::reference {

void add(const AddParams& p, std::span<const std::int8_t> x1, std::span<const std::int8_t> x2,
         std::span<std::int8_t> out) noexcept {
  // Budget: |x − zp| ≤ 255, so (x − zp)·2^20 ≤ 267 386 880 < 2^28; each requantized term is at
  // most that (m < 1), and a + b < 2^29: no int32 overflow anywhere.
  for (std::size_t i = 0; i < out.size(); ++i) {
    const std::int32_t d1 = (static_cast<std::int32_t>(x1[i]) - p.zp1) * (1 << kAddLeftShift);
    const std::int32_t d2 = (static_cast<std::int32_t>(x2[i]) - p.zp2) * (1 << kAddLeftShift);
    const std::int32_t sum = requantize(d1, p.m1, p.s1) + requantize(d2, p.m2, p.s2);
    out[i] = activate(sum, p.out, p.out_zp, p.act_min, p.act_max);
  }
}

}  // namespace edgegrasp::int8::kernels::reference
