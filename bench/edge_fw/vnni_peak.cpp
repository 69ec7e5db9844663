// The one-core int8 peak of this CPU, measured rather than assumed: 16 independent vpdpbusd zmm
// chains (enough to cover latency × throughput), counted in thread CPU time. Compiled with the
// AVX-512 VNNI flags; called only when CPUID reports them.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wuninitialized"
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#include <immintrin.h>
#pragma GCC diagnostic pop

#include <ctime>

#include "vnni_peak.hpp"

namespace edgegrasp::bench {

double vnni_peak_gmacs() noexcept {
  __m512i acc[16];
  for (int i = 0; i < 16; ++i) acc[i] = _mm512_set1_epi32(i);
  const __m512i a = _mm512_set1_epi32(0x01010101);
  const __m512i b = _mm512_set1_epi32(0x02020202);
  constexpr long kIters = 2'000'000;
  timespec t0{}, t1{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t0);
  for (long it = 0; it < kIters; ++it) {
    for (int i = 0; i < 16; ++i) acc[i] = _mm512_dpbusd_epi32(acc[i], a, b);
    __asm__ volatile("" : "+v"(acc[0]), "+v"(acc[5]), "+v"(acc[10]), "+v"(acc[15]));
  }
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t1);
  __m512i sum = acc[0];
  for (int i = 1; i < 16; ++i) sum = _mm512_add_epi32(sum, acc[i]);
  volatile int sink = _mm512_reduce_add_epi32(sum);
  (void)sink;
  const double s = static_cast<double>(t1.tv_sec - t0.tv_sec) +
                   1e-9 * static_cast<double>(t1.tv_nsec - t0.tv_nsec);
  return static_cast<double>(kIters) * 16.0 * 64.0 / s * 1e-9;
}

}  // namespace edgegrasp::bench
