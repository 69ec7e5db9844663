#pragma once
// Deterministic random numbers for the scene generator. std::uniform_*_distribution is not
// specified bit-for-bit by the standard, so the same seed could give different scenes with another
// standard library; this draws from SplitMix64 and maps bits to numbers itself.
#include <cstdint>

namespace edgegrasp::sim {

class Rng {
 public:
  explicit Rng(std::uint64_t seed) : state_(seed) {}

  std::uint64_t next_u64() {
    state_ += 0x9E3779B97F4A7C15ULL;
    std::uint64_t z = state_;
    z = (z ^ (z >> 30U)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27U)) * 0x94D049BB133111EBULL;
    return z ^ (z >> 31U);
  }
  // Uniform in [0, 1) with 53 random bits.
  double uniform() { return static_cast<double>(next_u64() >> 11U) * 0x1.0p-53; }
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  // Uniform integer in [lo, hi] (inclusive); the modulo bias is < 2^-40 for spans below 2^24.
  int uniform_int(int lo, int hi) {
    const auto span = static_cast<std::uint64_t>(static_cast<std::int64_t>(hi) - lo + 1);
    return lo + static_cast<int>(next_u64() % span);
  }
  bool chance(double p) { return uniform() < p; }

 private:
  std::uint64_t state_;
};

// Mixes a base seed and an index into an independent per-item seed (image i of a run with seed S).
inline std::uint64_t derive_seed(std::uint64_t base, std::uint64_t index) {
  Rng mix(base ^ (index * 0xD1B54A32D192ED03ULL));
  mix.next_u64();
  return mix.next_u64();
}

}  // namespace edgegrasp::sim
