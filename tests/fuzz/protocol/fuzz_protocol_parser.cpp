// libFuzzer target for the incremental parser. Seeds: the golden frames (tests/data/protocol).
// The first input byte picks a chunking; the rest is the stream. Properties checked:
//  - no crash, no out-of-bounds access (ASan), no UB (UBSan), bounded buffering;
//  - every message the parser accepts passes validate() and re-encodes to exactly the bytes it
//    was parsed from (the format has one encoding per message), both from the parser's view and
//    from its owning copy (to_owned).
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "edgegrasp/protocol/encoder.hpp"
#include "edgegrasp/protocol/parser.hpp"
#include "edgegrasp/protocol/payload.hpp"

namespace ep = edgegrasp::protocol;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  const std::size_t chunk = 1 + data[0] % 64;
  std::span<const std::uint8_t> stream(data + 1, size - 1);
  ep::Parser parser(ep::Limits{1u << 20});
  std::size_t frame_start = 0, pos = 0;
  std::vector<std::uint8_t> reencoded;
  while (pos < stream.size()) {
    const std::size_t n = std::min(chunk, stream.size() - pos);
    std::span<const std::uint8_t> in = stream.subspan(pos, n);
    for (;;) {
      const std::size_t before = in.size();
      const auto ev = parser.next(in);
      pos += before - in.size();
      if (ev.kind == ep::ParseEvent::Kind::kNeedMore) break;
      if (ev.kind == ep::ParseEvent::Kind::kError) return 0;
      const auto& msg = parser.message();
      if (!ep::validate(msg.message)) __builtin_trap();
      reencoded.clear();
      ep::encode(msg, reencoded);
      const auto original = stream.subspan(frame_start, pos - frame_start);
      if (!std::equal(reencoded.begin(), reencoded.end(), original.begin(), original.end())) {
        __builtin_trap();
      }
      if (ep::encode(ep::to_owned(msg)) != reencoded) __builtin_trap();
      frame_start = pos;
    }
    if (parser.buffered() > ep::kHeaderSize + (1u << 20)) __builtin_trap();
  }
  return 0;
}
