#pragma once

namespace edgegrasp::bench {
// GMAC/s of a vpdpbusd zmm loop on one core (thread CPU time).
double vnni_peak_gmacs() noexcept;
}  // namespace edgegrasp::bench
