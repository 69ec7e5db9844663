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
  const std::size_t channels = 1u + data[0] % 4u;
  if (size < 1 + 3 * channels + 2) return 0;
  std::vector<std::vector<std::uint16_t>> freqs;
  std::vector<ChannelTableView> views;
  for (std::size_t c = 0; c < channels; ++c) {
    const std::uint8_t* t = data + 1 + 3 * c;
    auto min_value = static_cast<std::int32_t>(static_cast<std::int8_t>(t[0]));
    freqs.push_back(table_from(t[1], t[2]));
    const auto n = static_cast<std::int32_t>(freqs.back().size() - 1);
    if (min_value + n - 1 > 127) min_value = 128 - n;
    views.push_back({min_value, {}});
  }
  for (std::size_t c = 0; c < channels; ++c) views[c].freq = freqs[c];
  CodingTables tables;
  if (tables.assign(views).error != Error::kOk) std::abort();  // table_from is always valid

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
