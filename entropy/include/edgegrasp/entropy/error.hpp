#pragma once

#include <cstdint>
#include <string_view>

namespace edgegrasp::entropy {

// Every way a table or a stream can be refused. kOk is the only success value.
enum class Error : std::uint8_t {
  kOk = 0,
  kNoChannels,           // a table set with zero channels
  kTooManyChannels,      // more than kMaxChannels
  kTableEmpty,           // n_c == 0
  kTableRange,           // min_c + n_c - 1 > 127
  kTableSize,            // freq array is not n_c + 1 long
  kTableZeroFrequency,   // some f[i] == 0
  kTableSum,             // the frequencies do not sum to 65 536
  kSymbolCountMismatch,  // the value count is not a multiple of the channel count
  kOutputTooSmall,       // the caller's buffer cannot hold the stream
  kStreamOddLength,      // a stream of 16-bit words has an odd byte count
  kStreamTruncated,      // decoding would read past the end of the stream
  kStreamTrailingBytes,  // all symbols decoded and bytes are left over
  kStreamBadFinalState,  // all bytes consumed but the state is not the encoder's initial 2^16
  kIndexCountMismatch,   // indexed coding: the table index count is not the value count
  kTableIndexRange,      // indexed coding: a table index ≥ the table count
};

// A stable, human-readable name for `e` ("stream truncated", ...).
std::string_view to_string(Error e) noexcept;

}  // namespace edgegrasp::entropy
