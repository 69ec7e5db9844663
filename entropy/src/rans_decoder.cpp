#include "edgegrasp/entropy/rans_decoder.hpp"

#include "edgegrasp/entropy/rans_indexed.hpp"

#include <algorithm>

namespace edgegrasp::entropy {
namespace {

class ForwardReader {
 public:
  explicit ForwardReader(std::span<const std::uint8_t> in) noexcept : in_(in) {}
  bool read16(std::uint32_t& word) noexcept {
    if (in_.size() - pos_ < 2) return false;
    word = static_cast<std::uint32_t>(in_[pos_]) | (static_cast<std::uint32_t>(in_[pos_ + 1]) << 8);
    pos_ += 2;
    return true;
  }
  [[nodiscard]] bool at_end() const noexcept { return pos_ == in_.size(); }

 private:
  std::span<const std::uint8_t> in_;
  std::size_t pos_ = 0;
};

// One decode step given the symbol's (cum, f) and slot = x & 0xFFFF. f·(x >> 16) ≤ 65 535², plus
// slot - cum < f, so x stays below 2^32; x ≥ 1 afterwards, so one read restores x ≥ 2^16.
bool advance(std::uint32_t& x, std::uint32_t cum, std::uint32_t f, ForwardReader& r) noexcept {
  const std::uint32_t slot = x & 0xFFFFu;
  x = f * (x >> 16) + slot - cum;
  while (x < kStateLow) {
    std::uint32_t word = 0;
    if (!r.read16(word)) return false;
    x = (x << 16) | word;
  }
  return true;
}

// Section 3's decoder into `out`; table_of(i) is value i's table, or nullptr to stop at i with
// kTableIndexRange.
template <typename TableOf>
DecodeResult decode_values(std::span<const std::uint8_t> stream, const CodingTables& tables,
                           TableOf table_of, std::span<std::int8_t> out) noexcept {
  const std::span<const std::uint32_t> cum = tables.cum();
  const std::span<const std::uint32_t> freq = tables.freq();

  ForwardReader r(stream);
  std::uint32_t hi = 0;
  std::uint32_t lo = 0;
  if (!r.read16(hi) || !r.read16(lo)) return {Error::kStreamTruncated, 0};
  std::uint32_t x = (hi << 16) | lo;

  for (std::size_t i = 0; i < out.size(); ++i) {
    const CodingTables::Channel* table = table_of(i);
    if (table == nullptr) return {Error::kTableIndexRange, i};
    const CodingTables::Channel& ch = *table;
    // cum[offset .. offset + n + 1] ascends from 0 to 65 536 with no repeats (f ≥ 1): the symbol
    // is the last entry ≤ slot, found among the first n + 1.
    const std::uint32_t slot = x & 0xFFFFu;
    const std::uint32_t* first = cum.data() + ch.offset;
    const std::uint32_t* last = first + ch.n + 2;
    const auto k = static_cast<std::size_t>(std::upper_bound(first, last, slot) - cum.data()) - 1;
    if (!advance(x, cum[k], freq[k], r)) return {Error::kStreamTruncated, i};
    const std::uint32_t index = static_cast<std::uint32_t>(k) - ch.offset;
    if (index < ch.n) {
      out[i] = static_cast<std::int8_t>(ch.min_value + static_cast<std::int32_t>(index));
      continue;
    }
    std::uint32_t byte = 0;
    for (int nibble = 0; nibble < 2; ++nibble) {
      const std::uint32_t sym = (x & 0xFFFFu) >> 12;
      if (!advance(x, sym << 12, kNibbleFrequency, r)) return {Error::kStreamTruncated, i};
      byte = (byte << 4) | sym;
    }
    out[i] = static_cast<std::int8_t>(static_cast<std::uint8_t>(byte));
  }
  if (!r.at_end()) return {Error::kStreamTrailingBytes, out.size()};
  if (x != kStateLow) return {Error::kStreamBadFinalState, out.size()};
  return {Error::kOk, out.size()};
}

}  // namespace

DecodeResult rans_decode(std::span<const std::uint8_t> stream, const CodingTables& tables,
                         std::span<std::int8_t> out) noexcept {
  if (tables.empty()) return {Error::kNoChannels, 0};
  if (stream.size() % 2 != 0) return {Error::kStreamOddLength, 0};
  const std::size_t channels = tables.channels();
  if (out.size() % channels != 0) return {Error::kSymbolCountMismatch, 0};
  return decode_values(
      stream, tables, [&](std::size_t i) { return &tables.channel(i % channels); }, out);
}

DecodeResult rans_decode_indexed(std::span<const std::uint8_t> stream,
                                 std::span<const std::uint8_t> table_index,
                                 const CodingTables& tables, std::span<std::int8_t> out) noexcept {
  if (tables.empty()) return {Error::kNoChannels, 0};
  if (stream.size() % 2 != 0) return {Error::kStreamOddLength, 0};
  if (table_index.size() != out.size()) return {Error::kIndexCountMismatch, 0};
  const std::size_t count = tables.channels();
  return decode_values(
      stream, tables,
      [&](std::size_t i) -> const CodingTables::Channel* {
        const std::size_t k = table_index[i];
        return k < count ? &tables.channel(k) : nullptr;
      },
      out);
}

}  // namespace edgegrasp::entropy
