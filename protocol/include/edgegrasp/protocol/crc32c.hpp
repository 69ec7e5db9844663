// CRC-32C (Castagnoli): reflected polynomial 0x82F63B78, initial value and final xor 0xFFFFFFFF.
// The check value of the ASCII string "123456789" is 0xE3069283.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>

namespace edgegrasp::protocol {

// CRC-32C of `data`. Uses the CPU's CRC instruction (SSE4.2 on x86-64, the CRC extension on
// AArch64) and carry-less multiplies when the running CPU has them, else a table-driven
// slice-by-8 loop; all give one result (Crc32cPath below).
std::uint32_t crc32c(std::span<const std::uint8_t> data);

// Continues a CRC: `crc32c(b, crc32c(a))` equals the CRC of `a` followed by `b`.
std::uint32_t crc32c(std::span<const std::uint8_t> data, std::uint32_t previous);

// Copies `src` to `dst` (src.size() bytes, not overlapping) and returns the CRC of `src`
// continued from `previous`, loading each byte once where the CPU folds with VPCLMULQDQ: the
// parser's one copy of a payload that spans reads costs about one memcpy, CRC included.
std::uint32_t crc32c_copy(std::span<const std::uint8_t> src, std::uint8_t* dst,
                          std::uint32_t previous = 0);

// The implementations behind crc32c(), for tests and benchmarks that force one. crc32c() picks
// by CPU and length: on x86-64 with AVX-512 one chain below 64 bytes, three-way below 256, the
// fold from 256, interleaved with three chains from 2 KiB; with SSE4.2 and PCLMUL alone one chain
// below 64 bytes, then three-way.
enum class Crc32cPath {
  kPortable,     // slice-by-8 tables: every CPU (armhf has nothing else)
  kInstruction,  // one chain of the CRC instruction (x86-64 SSE4.2; AArch64 with HWCAP_CRC32)
  kThreeWay,     // three chains merged with a carry-less multiply (x86-64 SSE4.2 + PCLMUL)
  kFold,         // 512-bit VPCLMULQDQ folding from 256 bytes (x86-64 AVX-512)
  kInterleaved,  // the fold with three CRC-instruction streams in its loop (the same CPUs)
};
// Whether this CPU (and build target) has `path`.
bool crc32c_available(Crc32cPath path);
// The CRC through `path` alone (each falls back to its own short-input code below its minimum);
// a path that is not available runs the portable loop.
std::uint32_t crc32c_via(Crc32cPath path, std::span<const std::uint8_t> data,
                         std::uint32_t previous = 0);
std::string_view to_string(Crc32cPath path);

}  // namespace edgegrasp::protocol
