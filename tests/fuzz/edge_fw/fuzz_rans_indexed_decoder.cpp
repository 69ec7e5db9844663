// libFuzzer target for entropy::rans_decode_indexed. The first bytes choose the table set (as in
// fuzz_rans_decoder: single-symbol, skewed and escape-heavy tables), the next two the value count
// N, the next N the table indices (a few of them out of range), the rest is the stream. The
// decoder must never read or write out of bounds, must refuse an out-of-range index, and whatever
// it accepts must survive an encode/decode round trip unchanged.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <span>
#include <vector>

#include "edgegrasp/entropy/rans_indexed.hpp"

namespace {

using namespace edgegrasp::entropy;

// Channel table from 3 bytes: min, n (1..16) and a skew seed; frequencies sum to 65 536.
std::vector<std::uint16_t> table_from(std::uint8_t n_byte, std::uint8_t skew) {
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

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 3) return 0;
  const std::size_t tables_n = 1u + data[0] % 4u;
  if (size < 1 + 3 * tables_n + 2) return 0;
  std::vector<std::vector<std::uint16_t>> freqs;
  std::vector<ChannelTableView> views;
  for (std::size_t c = 0; c < tables_n; ++c) {
    const std::uint8_t* t = data + 1 + 3 * c;
    auto min_value = static_cast<std::int32_t>(static_cast<std::int8_t>(t[0]));
    freqs.push_back(table_from(t[1], t[2]));
    const auto n = static_cast<std::int32_t>(freqs.back().size() - 1);
    if (min_value + n - 1 > 127) min_value = 128 - n;
    views.push_back({min_value, {}});
  }
  for (std::size_t c = 0; c < tables_n; ++c) views[c].freq = freqs[c];
  CodingTables tables;
  if (tables.assign(views).error != Error::kOk) std::abort();  // table_from is always valid

  const std::uint8_t* p = data + 1 + 3 * tables_n;
  const std::size_t count =
      (static_cast<std::size_t>(p[0]) | (static_cast<std::size_t>(p[1]) << 8)) % 1024u;
  const std::size_t head = 1 + 3 * tables_n + 2;
  if (size - head < count) return 0;
  // Index bytes below 0xf8 pick table byte % tables_n; 0xf8..0xff are kept as they are, out of
  // range for every table set here, so the kTableIndexRange path is covered too.
  std::vector<std::uint8_t> index(count);
  bool in_range = true;
  for (std::size_t i = 0; i < count; ++i) {
    const std::uint8_t b = p[2 + i];
    index[i] = b < 0xf8u ? static_cast<std::uint8_t>(b % tables_n) : b;
    in_range = in_range && index[i] < tables_n;
  }
  const std::span<const std::uint8_t> stream(p + 2 + count, size - head - count);

  std::vector<std::int8_t> values(count);
  const DecodeResult r = rans_decode_indexed(stream, index, tables, values);
  if (r.values_decoded > count) std::abort();
  if (r.error == Error::kOk && !in_range) std::abort();  // an out-of-range index was accepted
  if (r.error == Error::kTableIndexRange &&
      (r.values_decoded >= count || index[r.values_decoded] < tables_n))
    std::abort();  // the refusal must name the offending position
  if (r.error == Error::kOk) {
    // Whatever was accepted must survive encode -> decode unchanged (the stream itself need not
    // come back byte for byte; see fuzz_rans_decoder).
    std::vector<std::uint8_t> again(max_encoded_bytes(count));
    const EncodeResult e = rans_encode_indexed(values, index, tables, again);
    if (e.error != Error::kOk) std::abort();
    std::vector<std::int8_t> back(count);
    if (rans_decode_indexed(std::span(again).first(e.bytes), index, tables, back).error !=
        Error::kOk)
      std::abort();
    if (back != values) std::abort();
  }
  // A table index count that is not the value count is refused before anything is decoded (an
  // odd-length stream may be named first).
  if (count > 0) {
    const DecodeResult m =
        rans_decode_indexed(stream, std::span(index).first(count - 1), tables, values);
    if (m.values_decoded != 0 ||
        (m.error != Error::kIndexCountMismatch && m.error != Error::kStreamOddLength))
      std::abort();
  }
  return 0;
}
