#include "edgegrasp/entropy/error.hpp"

namespace edgegrasp::entropy {

std::string_view to_string(Error e) noexcept {
  switch (e) {
    case Error::kOk:
      return "ok";
    case Error::kNoChannels:
      return "table set has no channels";
    case Error::kTooManyChannels:
      return "table set has too many channels";
    case Error::kTableEmpty:
      return "table has no in-range symbols (n_c = 0)";
    case Error::kTableRange:
      return "table range exceeds int8 (min_c + n_c - 1 > 127)";
    case Error::kTableSize:
      return "table frequency count is not n_c + 1";
    case Error::kTableZeroFrequency:
      return "table has a zero frequency";
    case Error::kTableSum:
      return "table frequencies do not sum to 65536";
    case Error::kSymbolCountMismatch:
      return "value count is not a multiple of the channel count";
    case Error::kOutputTooSmall:
      return "output buffer too small";
    case Error::kStreamOddLength:
      return "stream length is odd";
    case Error::kStreamTruncated:
      return "stream truncated";
    case Error::kStreamTrailingBytes:
      return "stream has trailing bytes";
    case Error::kStreamBadFinalState:
      return "stream final state is not 2^16";
    case Error::kIndexCountMismatch:
      return "table index count is not the value count";
    case Error::kTableIndexRange:
      return "table index is not below the table count";
  }
  return "unknown entropy error";
}

}  // namespace edgegrasp::entropy
