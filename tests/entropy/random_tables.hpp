#pragma once
// Test helper: random valid tables for the rANS tests.

#include <algorithm>
#include <cstdint>
#include <random>
#include <stdexcept>
#include <vector>

#include "edgegrasp/entropy/coding_tables.hpp"
#include "edgegrasp/test_support/rng.hpp"

namespace edgegrasp::entropy::test {

using Rng = test_support::Rng;

struct OwnedTable {
  std::int32_t min_value = 0;
  std::vector<std::uint16_t> freq;
};

// n + 1 frequencies, each ≥ 1, summing to 65 536; `skew` concentrates mass on few symbols.
inline OwnedTable random_table(Rng& rng, std::int32_t min_value, std::uint32_t n, bool skew) {
  OwnedTable t;
  t.min_value = min_value;
  t.freq.assign(n + 1, 1);
  std::uint32_t left = kTotalFrequency - (n + 1);
  std::uniform_int_distribution<std::uint32_t> pick(0, n);
  while (left > 0) {
    const std::uint32_t i = skew ? std::min(pick(rng), pick(rng)) : pick(rng);
    const std::uint32_t room = 65535u - t.freq[i];
    std::uint32_t add = std::min<std::uint32_t>(left, 1u + (rng() % (skew ? 20000u : 600u)));
    add = std::min(add, room);
    t.freq[i] = static_cast<std::uint16_t>(t.freq[i] + add);
    left -= add;
  }
  return t;
}

inline CodingTables make_tables(const std::vector<OwnedTable>& owned) {
  std::vector<ChannelTableView> views;
  for (const OwnedTable& t : owned) views.push_back({t.min_value, t.freq});
  CodingTables tables;
  const TableStatus st = tables.assign(views);
  if (st.error != Error::kOk) throw std::runtime_error("test table invalid");
  return tables;
}

}  // namespace edgegrasp::entropy::test
