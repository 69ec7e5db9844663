#pragma once
// The random source of the randomized tests (tests/edge_fw, tests/entropy): std::mt19937 seeded
// with the test's fixed seed, drawn as uint32_t. Several tests compare against values derived
// from these exact sequences, so the engine, its seeding and range() must not change.

#include <cstdint>
#include <random>

namespace edgegrasp::test_support {

// mt19937 whose draws are uint32_t (its result_type is unsigned long, which -Wconversion flags);
// a UniformRandomBitGenerator, so the <random> distributions accept it.
struct Rng {
  using result_type = std::uint32_t;
  explicit Rng(std::uint32_t seed) : engine(seed) {}
  static constexpr result_type min() { return 0; }
  static constexpr result_type max() { return 0xFFFFFFFFu; }
  result_type operator()() { return static_cast<result_type>(engine()); }
  // A value in [lo, hi], inclusive, by one draw modulo the width (slightly biased; kept so).
  std::int32_t range(std::int32_t lo, std::int32_t hi) {
    return lo + static_cast<std::int32_t>((*this)() % static_cast<std::uint32_t>(hi - lo + 1));
  }
  std::mt19937 engine;
};

}  // namespace edgegrasp::test_support
