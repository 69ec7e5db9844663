// CRC-32C (Castagnoli): reflected polynomial 0x82F63B78, initial value and final xor 0xFFFFFFFF.
// The check value of the ASCII string "123456789" is 0xE3069283.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>

namespace edgegrasp::protocol {

// CRC-32C of `data`. Uses the CPU's CRC instruction (SSE4.2 on x86-64, the CRC extension on
// AArch64) when the running CPU has it, else a table-driven slice-by-8 loop; all give one result.
std::uint32_t crc32c(std::span<const std::uint8_t> data);

// Continues a CRC: `crc32c(b, crc32c(a))` equals the CRC of `a` followed by `b`.
std::uint32_t crc32c(std::span<const std::uint8_t> data, std::uint32_t previous);

// Copies `src` to `dst` (src.size() bytes, not overlapping) and returns the CRC of `src`
// continued from `previous`, loading each byte once where the CPU folds with VPCLMULQDQ: the
// parser's one copy of a payload that spans reads costs about one memcpy, CRC included.
std::uint32_t crc32c_copy(std::span<const std::uint8_t> src, std::uint8_t* dst,
                          std::uint32_t previous = 0);

// The portable slice-by-8 loop alone (for tests and benchmarks of the dispatch).
std::uint32_t crc32c_portable(std::span<const std::uint8_t> data, std::uint32_t previous = 0);

}  // namespace edgegrasp::protocol
