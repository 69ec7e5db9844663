#include "edgegrasp/entropy/rans_encoder.hpp"

#include "edgegrasp/entropy/rans_indexed.hpp"

namespace edgegrasp::entropy {
namespace {

// Writes 16-bit words from the end of the buffer towards its start: the encoder runs backwards
// over the symbols, so the last word it emits is the first word of the stream.
class BackwardWriter {
 public:
  explicit BackwardWriter(std::span<std::uint8_t> out) noexcept : out_(out), pos_(out.size()) {}
  bool emit16(std::uint32_t word) noexcept {
    if (pos_ < 2) return false;
    pos_ -= 2;
    out_[pos_] = static_cast<std::uint8_t>(word & 0xFFu);
    out_[pos_ + 1] = static_cast<std::uint8_t>((word >> 8) & 0xFFu);
    return true;
  }
  [[nodiscard]] std::size_t pos() const noexcept { return pos_; }

 private:
  std::span<std::uint8_t> out_;
  std::size_t pos_;
};

// One rANS step for (cum, f), f in [1, 65 535] (or 4096 for a nibble). x stays in [2^16, 2^32).
bool put(std::uint32_t& x, std::uint32_t cum, std::uint32_t f, BackwardWriter& w) noexcept {
  const std::uint32_t x_max = f << 16;  // ≤ 0xFFFF0000
  if (x >= x_max) {                     // at most once, see max_encoded_bytes()
    if (!w.emit16(x & 0xFFFFu)) return false;
    x >>= 16;
  }
  x = ((x / f) << 16) + (x % f) + cum;
  return true;
}

// Section 3's encoder over `values`; table_of(i) is value i's table, or nullptr to refuse the
// whole input with kTableIndexRange.
template <typename TableOf>
EncodeResult encode_values(std::span<const std::int8_t> values, const CodingTables& tables,
                           TableOf table_of, std::span<std::uint8_t> out) noexcept {
  const std::span<const std::uint32_t> cum = tables.cum();
  const std::span<const std::uint32_t> freq = tables.freq();

  BackwardWriter w(out);
  std::uint32_t x = kStateLow;
  for (std::size_t i = values.size(); i-- > 0;) {
    const CodingTables::Channel* table = table_of(i);
    if (table == nullptr) return {Error::kTableIndexRange, 0};
    const CodingTables::Channel& ch = *table;
    const std::int32_t v = values[i];
    const std::int32_t rel = v - ch.min_value;
    const bool in_range = rel >= 0 && static_cast<std::uint32_t>(rel) < ch.n;
    if (in_range) {
      const std::size_t k = ch.offset + static_cast<std::uint32_t>(rel);
      if (!put(x, cum[k], freq[k], w)) return {Error::kOutputTooSmall, 0};
      continue;
    }
    // Forward order is escape, high nibble, low nibble: put them in reverse.
    const auto u = static_cast<std::uint32_t>(static_cast<std::uint8_t>(v));
    const std::size_t esc = ch.offset + ch.n;
    if (!put(x, (u & 0xFu) << 12, kNibbleFrequency, w) ||
        !put(x, (u >> 4) << 12, kNibbleFrequency, w) || !put(x, cum[esc], freq[esc], w)) {
      return {Error::kOutputTooSmall, 0};
    }
  }
  if (!w.emit16(x & 0xFFFFu) || !w.emit16(x >> 16)) return {Error::kOutputTooSmall, 0};

  // Move the stream to the front of the caller's buffer.
  const std::size_t start = w.pos();
  const std::size_t bytes = out.size() - start;
  for (std::size_t j = 0; j < bytes; ++j) out[j] = out[start + j];
  return {Error::kOk, bytes};
}

}  // namespace

EncodeResult rans_encode(std::span<const std::int8_t> values, const CodingTables& tables,
                         std::span<std::uint8_t> out) noexcept {
  if (tables.empty()) return {Error::kNoChannels, 0};
  const std::size_t channels = tables.channels();
  if (values.size() % channels != 0) return {Error::kSymbolCountMismatch, 0};
  return encode_values(
      values, tables, [&](std::size_t i) { return &tables.channel(i % channels); }, out);
}

EncodeResult rans_encode_indexed(std::span<const std::int8_t> values,
                                 std::span<const std::uint8_t> table_index,
                                 const CodingTables& tables, std::span<std::uint8_t> out) noexcept {
  if (tables.empty()) return {Error::kNoChannels, 0};
  if (table_index.size() != values.size()) return {Error::kIndexCountMismatch, 0};
  const std::size_t count = tables.channels();
  return encode_values(
      values, tables,
      [&](std::size_t i) -> const CodingTables::Channel* {
        const std::size_t k = table_index[i];
        return k < count ? &tables.channel(k) : nullptr;
      },
      out);
}

}  // namespace edgegrasp::entropy
