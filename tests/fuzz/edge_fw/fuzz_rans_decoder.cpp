// libFuzzer target for entropy::rans_decode. The first bytes choose the tables (so the search
// covers single-symbol, skewed and escape-heavy tables), the next two the value count, the rest
// is the stream. The decoder must never read or write out of bounds, and whatever it accepts must
// survive an encode/decode round trip unchanged.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <span>
#include <vector>

#include "edgegrasp/entropy/rans_decoder.hpp"
#include "edgegrasp/entropy/rans_encoder.hpp"
#include "input_tables.hpp"

using namespace edgegrasp::entropy;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 3) return 0;
  const std::size_t channels = fuzz::table_count(data[0]);
  if (size < 1 + 3 * channels + 2) return 0;
  CodingTables tables;
  fuzz::tables_from(data, channels, tables);

  const std::uint8_t* p = data + 1 + 3 * channels;
  const std::size_t count =
      channels * ((static_cast<std::size_t>(p[0]) | (static_cast<std::size_t>(p[1]) << 8)) % 512u);
  const std::span<const std::uint8_t> stream(p + 2, size - (1 + 3 * channels + 2));

  std::vector<std::int8_t> values(count);
  const DecodeResult r = rans_decode(stream, tables, values);
  if (r.values_decoded > count) std::abort();
  if (r.error == Error::kOk) {
    // Whatever was accepted must survive encode -> decode unchanged. (The stream itself need not
    // come back byte for byte: an escape may carry an in-range value, and the first word may put
    // the initial state below 2^16; the encoder produces neither.)
    std::vector<std::uint8_t> again(max_encoded_bytes(count));
    const EncodeResult e = rans_encode(values, tables, again);
    if (e.error != Error::kOk) std::abort();
    std::vector<std::int8_t> back(count);
    if (rans_decode(std::span(again).first(e.bytes), tables, back).error != Error::kOk)
      std::abort();
    if (back != values) std::abort();
  }
  return 0;
}
