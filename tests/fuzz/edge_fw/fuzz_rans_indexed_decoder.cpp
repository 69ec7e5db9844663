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
#include "input_tables.hpp"

using namespace edgegrasp::entropy;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 3) return 0;
  const std::size_t tables_n = fuzz::table_count(data[0]);
  if (size < 1 + 3 * tables_n + 2) return 0;
  CodingTables tables;
  fuzz::tables_from(data, tables_n, tables);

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
