// x86-64 ADD: the AVX-512 loop for the x86-avx512vnni Isa, else the AVX2 one (every Isa of the
// x86 family has AVX2), the reference for the tail.
#include "edgegrasp/int8/kernels/add.hpp"

#include "add_isa.hpp"
#include "edgegrasp/int8/kernels/reference/add.hpp"

namespace edgegrasp::int8::kernels {

void add(const AddParams& p, Isa isa, std::span<const std::int8_t> x1,
         std::span<const std::int8_t> x2, std::span<std::int8_t> out) noexcept {
  const std::size_t done = isa == Isa::kX86Avx512Vnni
                               ? x86::add_avx512(p, x1.data(), x2.data(), out.data(), out.size())
                               : x86::add_avx2(p, x1.data(), x2.data(), out.data(), out.size());
  reference::add(p, x1.subspan(done), x2.subspan(done), out.subspan(done));
}

}  // namespace edgegrasp::int8::kernels
