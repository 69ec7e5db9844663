#pragma once
// Coding tables chosen by fuzzer input, shared by the rANS fuzzers: byte 0 picks 1..4 tables and
// 3 bytes per table shape each (minimum value, symbol count 1..16, skew), so the search covers
// single-symbol, skewed and escape-heavy tables.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <vector>

#include "edgegrasp/entropy/coding_tables.hpp"

namespace edgegrasp::entropy::fuzz {

// Channel table from 3 bytes: min, n (1..16) and a skew seed; frequencies sum to 65 536.
inline std::vector<std::uint16_t> table_from(std::uint8_t n_byte, std::uint8_t skew) {
  const std::uint32_t n = 1u + n_byte % 16u;
  std::vector<std::uint16_t> f(n + 1, 1);
  std::uint32_t left = kTotalFrequency - (n + 1);
  // Geometric-ish: symbol i gets half of what is left, rotated by `skew`.
  for (std::uint32_t i = 0; i < n + 1 && left > 0; ++i) {
    const std::uint32_t idx = (i + skew) % (n + 1);
    const std::uint32_t add = (i == n) ? left : left / 2u;
    const std::uint32_t room = 65535u - f[idx];
    const std::uint32_t take = add < room ? add : room;
    f[idx] = static_cast<std::uint16_t>(f[idx] + take);
    left -= take;
  }
  for (std::uint32_t i = 0; left > 0; ++i) {  // spill any rest (only if one entry saturated)
    const std::uint32_t room = 65535u - f[i];
    const std::uint32_t take = left < room ? left : room;
    f[i] = static_cast<std::uint16_t>(f[i] + take);
    left -= take;
  }
  return f;
}

// The number of tables byte 0 asks for (1..4); the input needs 1 + 3 * that many bytes for them.
inline std::size_t table_count(std::uint8_t first) {
  return 1u + first % 4u;
}

// Fills `tables` from data[1 .. 1 + 3 * count); aborts if the result is refused (table_from is
// always valid, so a refusal is a bug of the tables, not of the input).
inline void tables_from(const std::uint8_t* data, std::size_t count, CodingTables& tables) {
  std::vector<std::vector<std::uint16_t>> freqs;
  std::vector<ChannelTableView> views;
  for (std::size_t c = 0; c < count; ++c) {
    const std::uint8_t* t = data + 1 + 3 * c;
    auto min_value = static_cast<std::int32_t>(static_cast<std::int8_t>(t[0]));
    freqs.push_back(table_from(t[1], t[2]));
    const auto n = static_cast<std::int32_t>(freqs.back().size() - 1);
    if (min_value + n - 1 > 127) min_value = 128 - n;
    views.push_back({min_value, {}});
  }
  for (std::size_t c = 0; c < count; ++c) views[c].freq = freqs[c];
  if (tables.assign(views).error != Error::kOk) std::abort();
}

}  // namespace edgegrasp::entropy::fuzz
