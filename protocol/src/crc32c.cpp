#include "edgegrasp/protocol/crc32c.hpp"

#include <algorithm>
#include <array>
#include <cstring>

#include "crc32c_header.hpp"

#if defined(__x86_64__)
#include <immintrin.h>
#elif defined(__aarch64__)
#include <arm_acle.h>
#include <asm/hwcap.h>
#include <sys/auxv.h>
#endif

namespace edgegrasp::protocol {
namespace {

constexpr std::uint32_t kPolynomial = 0x82F63B78u;  // reflected Castagnoli

// tables[k][b] is the CRC contribution of byte b followed by k zero bytes (slice-by-8).
using Tables = std::array<std::array<std::uint32_t, 256>, 8>;

constexpr Tables make_tables() {
  Tables t{};
  for (std::uint32_t b = 0; b < 256; ++b) {
    std::uint32_t crc = b;
    for (int bit = 0; bit < 8; ++bit) crc = (crc >> 1) ^ ((crc & 1u) != 0 ? kPolynomial : 0u);
    t[0][b] = crc;
  }
  for (std::size_t k = 1; k < 8; ++k) {
    for (std::size_t b = 0; b < 256; ++b) t[k][b] = (t[k - 1][b] >> 8) ^ t[0][t[k - 1][b] & 0xFFu];
  }
  return t;
}

constexpr Tables kTables = make_tables();

std::uint32_t update_portable(std::uint32_t crc, const std::uint8_t* p, std::size_t n) {
  while (n >= 8) {
    std::uint32_t lo = 0;
    std::uint32_t hi = 0;
    std::memcpy(&lo, p, 4);
    std::memcpy(&hi, p + 4, 4);
    // Little-endian host assumed (x86-64, AArch64 and ARMv7 Linux are all little-endian).
    lo ^= crc;
    crc = kTables[7][lo & 0xFFu] ^ kTables[6][(lo >> 8) & 0xFFu] ^ kTables[5][(lo >> 16) & 0xFFu] ^
          kTables[4][lo >> 24] ^ kTables[3][hi & 0xFFu] ^ kTables[2][(hi >> 8) & 0xFFu] ^
          kTables[1][(hi >> 16) & 0xFFu] ^ kTables[0][hi >> 24];
    p += 8;
    n -= 8;
  }
  while (n-- > 0) crc = (crc >> 8) ^ kTables[0][(crc ^ *p++) & 0xFFu];
  return crc;
}

#if defined(__x86_64__)
__attribute__((target("sse4.2"))) inline std::uint32_t update_hw(std::uint32_t crc,
                                                                 const std::uint8_t* p,
                                                                 std::size_t n) {
  std::uint64_t c = crc;
  while (n >= 8) {
    std::uint64_t v = 0;
    std::memcpy(&v, p, 8);
    c = _mm_crc32_u64(c, v);
    p += 8;
    n -= 8;
  }
  auto c32 = static_cast<std::uint32_t>(c);
  // The last 0..7 bytes in at most three steps (the header's 20 bytes: 8 + 8 + 4).
  if ((n & 4) != 0) {
    std::uint32_t v = 0;
    std::memcpy(&v, p, 4);
    c32 = _mm_crc32_u32(c32, v);
    p += 4;
  }
  if ((n & 2) != 0) {
    std::uint16_t v = 0;
    std::memcpy(&v, p, 2);
    c32 = _mm_crc32_u16(c32, v);
    p += 2;
  }
  if ((n & 1) != 0) c32 = _mm_crc32_u8(c32, *p);
  return c32;
}
bool has_hw() {
  return __builtin_cpu_supports("sse4.2");
}

// ---- Folding with carry-less multiplies (AVX-512 VPCLMULQDQ) ----
// A 16-byte block loaded little-endian is the bit-reflected form of a degree-<128 polynomial
// X = A·x^64 + B (A in the low qword: the wire's first bytes carry the highest powers). For
// reflected 64-bit operands, clmul(rev(a), rev(b)) = rev128(a·b·x), so with
//   k_a = x^(D+63) mod P and k_b = x^(D-1) mod P (each reflected into a qword's top 32 bits),
//   clmul(A, k_a) ^ clmul(B, k_b) ≡ X·x^D (mod P), a polynomial of degree < 96.
// Folding advances a lane by D bits with two multiplies; XOR the next block in and repeat. What
// remains is one 16-byte block R ≡ the message (mod P), and the CRC instruction over R from
// state 0 gives R·x^32 mod P, the CRC register, so no Barrett reduction is needed. The initial
// register enters as an XOR into the first 4 bytes (r·x^(8n) = (r·x^(8n-32))·x^32).

// x^n mod P, non-reflected (bit i = coefficient of x^i); P = 0x1EDC6F41 with x^32 implied.
constexpr std::uint32_t x_pow_mod(std::uint32_t n) {
  std::uint32_t r = 1;
  for (std::uint32_t i = 0; i < n; ++i) r = (r << 1) ^ ((r & 0x80000000u) != 0 ? 0x1EDC6F41u : 0u);
  return r;
}
constexpr std::uint64_t reflected_qword(std::uint32_t poly) {
  std::uint32_t rev = 0;
  for (int i = 0; i < 32; ++i) rev |= ((poly >> i) & 1u) << (31 - i);
  return std::uint64_t{rev} << 32;
}
struct FoldConstants {
  std::uint64_t a, b;
};
constexpr FoldConstants fold_by(std::uint32_t bits) {
  return {reflected_qword(x_pow_mod(bits + 63)), reflected_qword(x_pow_mod(bits - 1))};
}
constexpr FoldConstants kFold128 = fold_by(128);
constexpr FoldConstants kFold256 = fold_by(256);
constexpr FoldConstants kFold384 = fold_by(384);
// kFoldBlocks[k]: advance by k 64-byte blocks (index 0 unused).
constexpr FoldConstants kFoldBlocks[7] = {
    {}, fold_by(512), fold_by(1024), fold_by(1536), fold_by(2048), fold_by(2560), fold_by(3072)};
constexpr std::size_t kMinFoldBytes = 256;  // the fold's least input (four 64-byte registers)

// ---- Three CRC-instruction streams merged with one carry-less multiply each ----
// The CRC instruction has a latency of 3 cycles and a throughput of 1 per cycle, so one chain
// runs at a third of its speed. Three streams of w words (A, B, C, from states crc, 0, 0) give
// the register of A‖B‖C as a·x^(128w) ⊕ b·x^(64w) ⊕ c (mod P): the register is linear in the
// state and the data. For a reflected 32-bit r and k = reflect(x^(64j-33) mod P), clmul(r, k) is
// the 8-byte message r·x^(64j-32) (the product's bit order adds one x), and the CRC instruction
// over it from 0 multiplies by x^32: r·x^(64j), r shifted over j zero words.
constexpr std::size_t kMaxStreamWords = 128;  // a stream of up to 1 KiB; longer inputs loop
constexpr std::size_t kShiftWords = 3 * kMaxStreamWords;

constexpr std::uint32_t reflect32(std::uint32_t poly) {
  std::uint32_t rev = 0;
  for (int i = 0; i < 32; ++i) rev |= ((poly >> i) & 1u) << (31 - i);
  return rev;
}
// kShift[j] = reflect(x^(64j-33) mod P), j = 1..kShiftWords (index 0 unused).
using ShiftTable = std::array<std::uint32_t, kShiftWords + 1>;
constexpr ShiftTable make_shift_table() {
  ShiftTable t{};
  std::uint32_t r = x_pow_mod(31);
  for (std::size_t j = 1; j <= kShiftWords; ++j) {
    t[j] = reflect32(r);
    for (int i = 0; i < 64; ++i) r = (r << 1) ^ ((r & 0x80000000u) != 0 ? 0x1EDC6F41u : 0u);
  }
  return t;
}
constexpr ShiftTable kShift = make_shift_table();

#define EDGEGRASP_CLMUL_TARGET __attribute__((target("sse4.2,pclmul")))

// r followed by `words` (1..kShiftWords) zero words.
EDGEGRASP_CLMUL_TARGET inline std::uint32_t shift_words(std::uint32_t r, std::size_t words) {
  const __m128i product =
      _mm_clmulepi64_si128(_mm_cvtsi32_si128(static_cast<int>(r)),
                           _mm_cvtsi32_si128(static_cast<int>(kShift[words])), 0x00);
  return static_cast<std::uint32_t>(
      _mm_crc32_u64(0, static_cast<std::uint64_t>(_mm_cvtsi128_si64(product))));
}
EDGEGRASP_CLMUL_TARGET inline std::uint64_t load64(const std::uint8_t* p) {
  std::uint64_t v = 0;
  std::memcpy(&v, p, 8);
  return v;
}
struct Streams {
  std::uint64_t a, b, c;
};
// The registers of three consecutive streams of `words` words at p, the first from `crc`.
EDGEGRASP_CLMUL_TARGET inline Streams three_streams(std::uint32_t crc, const std::uint8_t* p,
                                                    std::size_t words) {
  const std::size_t stride = 8 * words;
  Streams s{crc, 0, 0};
  for (std::size_t at = 0; at < stride; at += 8) {
    s.a = _mm_crc32_u64(s.a, load64(p + at));
    s.b = _mm_crc32_u64(s.b, load64(p + stride + at));
    s.c = _mm_crc32_u64(s.c, load64(p + 2 * stride + at));
  }
  return s;
}
EDGEGRASP_CLMUL_TARGET std::uint32_t update_3way(std::uint32_t crc, const std::uint8_t* p,
                                                 std::size_t n) {
  while (n >= 24) {
    const std::size_t words = std::min(n / 24, kMaxStreamWords);
    const Streams s = three_streams(crc, p, words);
    crc = shift_words(static_cast<std::uint32_t>(s.a), 2 * words) ^
          shift_words(static_cast<std::uint32_t>(s.b), words) ^ static_cast<std::uint32_t>(s.c);
    p += 24 * words;
    n -= 24 * words;
  }
  return update_hw(crc, p, n);
}
bool has_3way() {
  return __builtin_cpu_supports("sse4.2") && __builtin_cpu_supports("pclmul");
}
// Below: one chain (three short streams and two merges cost more than they save).
constexpr std::size_t kMin3WayBytes = 64;

#define EDGEGRASP_FOLD_TARGET __attribute__((target("avx512f,vpclmulqdq,pclmul,sse4.2")))

EDGEGRASP_FOLD_TARGET inline __m128i constants128(FoldConstants k) {
  return _mm_set_epi64x(static_cast<long long>(k.b), static_cast<long long>(k.a));
}
EDGEGRASP_FOLD_TARGET inline __m512i constants512(FoldConstants k) {
  const auto a = static_cast<long long>(k.a);
  const auto b = static_cast<long long>(k.b);
  return _mm512_set_epi64(b, a, b, a, b, a, b, a);
}
EDGEGRASP_FOLD_TARGET inline __m128i fold128(__m128i x, __m128i k) {
  return _mm_xor_si128(_mm_clmulepi64_si128(x, k, 0x00), _mm_clmulepi64_si128(x, k, 0x11));
}
// x advanced by the constants' distance, XOR next (per 128-bit lane).
EDGEGRASP_FOLD_TARGET inline __m512i fold512(__m512i x, __m512i k, __m512i next) {
  return _mm512_ternarylogic_epi64(_mm512_clmulepi64_epi128(x, k, 0x00),
                                   _mm512_clmulepi64_epi128(x, k, 0x11), next, 0x96);
}
// The next 64 bytes at `at`, also stored to dst + at when copying.
template <bool kCopy>
EDGEGRASP_FOLD_TARGET inline __m512i take512(const std::uint8_t* src, std::uint8_t* dst,
                                             std::size_t at) {
  const __m512i v = _mm512_loadu_si512(src + at);
  if constexpr (kCopy) _mm512_storeu_si512(dst + at, v);
  return v;
}

// CRC of src[0, n) continued from `crc`; with kCopy, src is also copied to dst in the same pass
// (the bytes are loaded once). `dst` is not touched (may be null) without kCopy.
// With kStreams, each of the first `streams->steps` 256-byte steps of the main loop also runs
// kStepWords words of three CRC-instruction streams at streams->at (see update_interleaved).
constexpr std::size_t kStepWords = 5;
struct StreamJob {
  const std::uint8_t* at;  // three consecutive streams of 8·kStepWords·steps bytes
  std::size_t steps;
  Streams registers;  // out: each stream's register from 0
};
template <bool kCopy, bool kStreams = false>
EDGEGRASP_FOLD_TARGET std::uint32_t fold(std::uint32_t crc, const std::uint8_t* src,
                                         std::uint8_t* dst, std::size_t n,
                                         StreamJob* streams = nullptr) {
  if (n < kMinFoldBytes) {
    if constexpr (kCopy) std::memcpy(dst, src, n);
    return update_hw(crc, src, n);
  }
  const __m512i k2048 = constants512(kFoldBlocks[4]);  // 4 registers of 64 bytes
  __m512i x0 =
      _mm512_xor_si512(take512<kCopy>(src, dst, 0), _mm512_set_epi64(0, 0, 0, 0, 0, 0, 0, crc));
  __m512i x1 = take512<kCopy>(src, dst, 64);
  __m512i x2 = take512<kCopy>(src, dst, 128);
  __m512i x3 = take512<kCopy>(src, dst, 192);
  std::size_t at = 256;
  [[maybe_unused]] Streams regs{0, 0, 0};
  [[maybe_unused]] std::size_t stream_at = 0;
  [[maybe_unused]] const std::size_t stride = kStreams ? 8 * kStepWords * streams->steps : 0;
  for (; n - at >= 256; at += 256) {
    x0 = fold512(x0, k2048, take512<kCopy>(src, dst, at));
    x1 = fold512(x1, k2048, take512<kCopy>(src, dst, at + 64));
    x2 = fold512(x2, k2048, take512<kCopy>(src, dst, at + 128));
    x3 = fold512(x3, k2048, take512<kCopy>(src, dst, at + 192));
    if constexpr (kStreams) {
      if (stream_at < stride) {
        const std::uint8_t* q = streams->at + stream_at;
        for (std::size_t w = 0; w < kStepWords; ++w) {
          regs.a = _mm_crc32_u64(regs.a, load64(q + 8 * w));
          regs.b = _mm_crc32_u64(regs.b, load64(q + stride + 8 * w));
          regs.c = _mm_crc32_u64(regs.c, load64(q + 2 * stride + 8 * w));
        }
        stream_at += 8 * kStepWords;
      }
    }
  }
  if constexpr (kStreams) streams->registers = regs;
  // What is left: the four registers and `tail` (0..3) 64-byte blocks. Register i is
  // 512·(3 - i + tail) bits from the end, block t 512·(tail - 1 - t): every one is folded by its
  // own distance in parallel and XORed, one multiply deep instead of a chain of up to six.
  const std::size_t tail = (n - at) / 64;
  const __m512i zero = _mm512_setzero_si512();
  __m512i x =
      _mm512_ternarylogic_epi64(fold512(x0, constants512(kFoldBlocks[3 + tail]), zero),
                                fold512(x1, constants512(kFoldBlocks[2 + tail]), zero),
                                fold512(x2, constants512(kFoldBlocks[1 + tail]), zero), 0x96);
  x = tail == 0 ? _mm512_xor_si512(x, x3)
                : _mm512_xor_si512(x, fold512(x3, constants512(kFoldBlocks[tail]), zero));
  for (std::size_t t = 0; t < tail; ++t, at += 64) {
    const __m512i block = take512<kCopy>(src, dst, at);
    const std::size_t distance = tail - 1 - t;
    x = distance == 0 ? _mm512_xor_si512(x, block)
                      : fold512(block, constants512(kFoldBlocks[distance]), x);
  }
  // The four 128-bit lanes, oldest first, are 384, 256, 128 and 0 bits from the end.
  alignas(64) std::uint8_t lanes[64];
  _mm512_store_si512(lanes, x);
  __m128i r = _mm_xor_si128(
      fold128(_mm_load_si128(reinterpret_cast<const __m128i*>(lanes)), constants128(kFold384)),
      fold128(_mm_load_si128(reinterpret_cast<const __m128i*>(lanes + 16)),
              constants128(kFold256)));
  r = _mm_xor_si128(r, fold128(_mm_load_si128(reinterpret_cast<const __m128i*>(lanes + 32)),
                               constants128(kFold128)));
  r = _mm_xor_si128(r, _mm_load_si128(reinterpret_cast<const __m128i*>(lanes + 48)));
  const __m128i k128 = constants128(kFold128);
  for (; n - at >= 16; at += 16) {
    const __m128i v = _mm_loadu_si128(reinterpret_cast<const __m128i*>(src + at));
    if constexpr (kCopy) _mm_storeu_si128(reinterpret_cast<__m128i*>(dst + at), v);
    r = _mm_xor_si128(fold128(r, k128), v);
  }
  std::uint64_t c = _mm_crc32_u64(0, static_cast<std::uint64_t>(_mm_cvtsi128_si64(r)));
  c = _mm_crc32_u64(c, static_cast<std::uint64_t>(_mm_extract_epi64(r, 1)));
  if constexpr (kCopy) std::memcpy(dst + at, src + at, n - at);
  return update_hw(static_cast<std::uint32_t>(c), src + at, n - at);
}

// The fold's tail below 64 bytes is serial (a 16-byte fold each, then the CRC instruction): at
// 1200 bytes (48 over) 29.4 ns in all against 26.6 ns this way; so the n mod 64 bytes at the front
// go through the CRC instruction from `crc` while the fold runs from 0 over the rest, and the two
// meet with one multiply (as in update_3way). Above 3 KiB (the shift table) the head is simply
// taken first.
EDGEGRASP_FOLD_TARGET std::uint32_t update_fold(std::uint32_t crc, const std::uint8_t* p,
                                                std::size_t n) {
  const std::size_t head = n % 64;
  // Below 32 bytes the serial tail (one 16-byte fold, a few CRC steps) costs less than the merge
  // (a 4 MiB stream of 1232-byte slices: 27.2 ns folded whole, 28.0 with the head merged).
  if (n < kMinFoldBytes + head || head < 32) return fold<false>(crc, p, nullptr, n);
  const std::size_t body = n - head;
  if (body / 8 > kShiftWords) return fold<false>(update_hw(crc, p, head), p + head, nullptr, body);
  const std::uint32_t head_crc = update_hw(crc, p, head);
  return shift_words(head_crc, body / 8) ^ fold<false>(0, p + head, nullptr, body);
}
EDGEGRASP_FOLD_TARGET std::uint32_t copy_fold(std::uint32_t crc, const std::uint8_t* src,
                                              std::uint8_t* dst, std::size_t n) {
  return fold<true>(crc, src, dst, n);
}

// The fold (8 zmm multiplies per 256 bytes, ~16 cycles on this VM's Zen 5: the multiplier's
// throughput) leaves the CRC instruction's unit idle; three streams of 5 words each per step
// (15 instructions, ~16 cycles at one per cycle) run in the same loop, so a step takes 376 bytes
// instead of 256. Layout: [head < 64][fold: a multiple of 64][three streams of 40·steps bytes];
// head (from `crc`), fold and streams (from 0) meet by shifts (as in update_3way). Streams run in
// at most kMaxStreamSteps steps (the shift table); the fold takes the rest of a longer input.
constexpr std::size_t kStepBytes = 256 + 3 * 8 * kStepWords;  // 376
constexpr std::size_t kMaxStreamSteps = kShiftWords / (3 * kStepWords);
// From 696 bytes (one step) it is correct; it pays from about 2 KiB (a 4 MiB stream of 1232-byte
// slices: 28.6 ns each interleaved, 27.2 folded; 4 KiB: 59 against 72 ns).
constexpr std::size_t kMinStreamsBytes = 320 + kStepBytes;
constexpr std::size_t kMinInterleavedBytes = 2048;
EDGEGRASP_FOLD_TARGET std::uint32_t update_interleaved(std::uint32_t crc, const std::uint8_t* p,
                                                       std::size_t n) {
  if (n < kMinStreamsBytes) return update_fold(crc, p, n);
  // n - 376·steps >= 320 leaves the fold >= 256 + 256·steps bytes: a main-loop pass per step.
  const std::size_t steps = std::min((n - 320) / kStepBytes, kMaxStreamSteps);
  const std::size_t stream_bytes = 3 * 8 * kStepWords * steps;
  const std::size_t fold_bytes = (n - stream_bytes) / 64 * 64;
  const std::size_t head = n - stream_bytes - fold_bytes;
  const std::size_t after_head_words = (fold_bytes + stream_bytes) / 8;
  const bool merge_head = after_head_words <= kShiftWords;
  const std::uint32_t head_crc = update_hw(crc, p, head);
  StreamJob job{p + head + fold_bytes, steps, {}};
  const std::uint32_t folded =
      fold<false, true>(merge_head ? 0 : head_crc, p + head, nullptr, fold_bytes, &job);
  const std::size_t stream_words = kStepWords * steps;
  std::uint32_t out = shift_words(folded, 3 * stream_words) ^
                      shift_words(static_cast<std::uint32_t>(job.registers.a), 2 * stream_words) ^
                      shift_words(static_cast<std::uint32_t>(job.registers.b), stream_words) ^
                      static_cast<std::uint32_t>(job.registers.c);
  if (merge_head) out ^= shift_words(head_crc, after_head_words);
  return out;
}

// The fastest for each length on a CPU with the fold.
EDGEGRASP_FOLD_TARGET std::uint32_t update_best_fold(std::uint32_t crc, const std::uint8_t* p,
                                                     std::size_t n) {
  if (n < kMin3WayBytes) return update_hw(crc, p, n);
  if (n < kMinFoldBytes) return update_3way(crc, p, n);
  if (n < kMinInterleavedBytes) return update_fold(crc, p, n);
  return update_interleaved(crc, p, n);
}
#undef EDGEGRASP_FOLD_TARGET

bool has_fold() {
  return __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("vpclmulqdq") &&
         __builtin_cpu_supports("pclmul") && __builtin_cpu_supports("sse4.2");
}
#elif defined(__aarch64__)
__attribute__((target("+crc"))) std::uint32_t update_hw(std::uint32_t crc, const std::uint8_t* p,
                                                        std::size_t n) {
  while (n >= 8) {
    std::uint64_t v = 0;
    std::memcpy(&v, p, 8);
    crc = __crc32cd(crc, v);
    p += 8;
    n -= 8;
  }
  if ((n & 4) != 0) {
    std::uint32_t v = 0;
    std::memcpy(&v, p, 4);
    crc = __crc32cw(crc, v);
    p += 4;
  }
  if ((n & 2) != 0) {
    std::uint16_t v = 0;
    std::memcpy(&v, p, 2);
    crc = __crc32ch(crc, v);
    p += 2;
  }
  if ((n & 1) != 0) crc = __crc32cb(crc, *p);
  return crc;
}
bool has_hw() {
  return (getauxval(AT_HWCAP) & HWCAP_CRC32) != 0;
}
#endif

using UpdateFn = std::uint32_t (*)(std::uint32_t, const std::uint8_t*, std::size_t);
using CopyFn = std::uint32_t (*)(std::uint32_t, const std::uint8_t*, std::uint8_t*, std::size_t);

// Every path with whether this CPU has it (portable first: always there).
struct PathEntry {
  Crc32cPath path;
  UpdateFn update;
  bool available;
};
#if defined(__x86_64__)
const std::array<PathEntry, 5> kPaths{{
    {Crc32cPath::kPortable, &update_portable, true},
    {Crc32cPath::kInstruction, &update_hw, has_hw()},
    {Crc32cPath::kThreeWay, &update_3way, has_3way()},
    {Crc32cPath::kFold, &update_fold, has_fold()},
    {Crc32cPath::kInterleaved, &update_interleaved, has_fold()},
}};
EDGEGRASP_CLMUL_TARGET std::uint32_t update_best_3way(std::uint32_t crc, const std::uint8_t* p,
                                                      std::size_t n) {
  return n < kMin3WayBytes ? update_hw(crc, p, n) : update_3way(crc, p, n);
}
#undef EDGEGRASP_CLMUL_TARGET
const UpdateFn kUpdate = has_fold()   ? &update_best_fold
                         : has_3way() ? &update_best_3way
                         : has_hw()   ? &update_hw
                                      : &update_portable;
std::uint32_t copy_then_update(std::uint32_t crc, const std::uint8_t* src, std::uint8_t* dst,
                               std::size_t n) {
  if (n != 0) std::memcpy(dst, src, n);
  return kUpdate(crc, dst, n);
}
// Below the fold's least input, copy and then three-way; from there the fold's one pass (which
// loads each byte once) beats a copy and a second pass by 5-7 ns at 0.4-1.2 KB.
std::uint32_t copy_best_fold(std::uint32_t crc, const std::uint8_t* src, std::uint8_t* dst,
                             std::size_t n) {
  return n < kMinFoldBytes ? copy_then_update(crc, src, dst, n) : copy_fold(crc, src, dst, n);
}
const CopyFn kCopyFn = has_fold() ? &copy_best_fold : &copy_then_update;
#elif defined(__aarch64__)
const std::array<PathEntry, 2> kPaths{{
    {Crc32cPath::kPortable, &update_portable, true},
    {Crc32cPath::kInstruction, &update_hw, has_hw()},
}};
const UpdateFn kUpdate = has_hw() ? &update_hw : &update_portable;
#else
const std::array<PathEntry, 1> kPaths{{{Crc32cPath::kPortable, &update_portable, true}}};
const UpdateFn kUpdate = &update_portable;
#endif
#if !defined(__x86_64__)
std::uint32_t copy_then_update(std::uint32_t crc, const std::uint8_t* src, std::uint8_t* dst,
                               std::size_t n) {
  if (n != 0) std::memcpy(dst, src, n);
  return kUpdate(crc, dst, n);
}
const CopyFn kCopyFn = &copy_then_update;
#endif

// The frame header's 20 CRC'd bytes: straight-line CRC instructions where the CPU has them,
// without the length dispatch of kUpdate (a 20-byte input always takes update_hw there).
#if defined(__x86_64__)
__attribute__((target("sse4.2"))) std::uint32_t update_header_hw(std::uint32_t crc,
                                                                 const std::uint8_t* p) {
  return update_hw(crc, p, detail::kCrcHeaderBytes);
}
std::uint32_t update_header_portable(std::uint32_t crc, const std::uint8_t* p) {
  return update_portable(crc, p, detail::kCrcHeaderBytes);
}
using HeaderFn = std::uint32_t (*)(std::uint32_t, const std::uint8_t*);
const HeaderFn kUpdateHeader = has_hw() ? &update_header_hw : &update_header_portable;
#endif

const PathEntry* find_path(Crc32cPath path) {
  for (const auto& e : kPaths) {
    if (e.path == path && e.available) return &e;
  }
  return nullptr;
}

}  // namespace

std::uint32_t crc32c(std::span<const std::uint8_t> data, std::uint32_t previous) {
  return ~kUpdate(~previous, data.data(), data.size());
}

std::uint32_t crc32c_copy(std::span<const std::uint8_t> src, std::uint8_t* dst,
                          std::uint32_t previous) {
  return ~kCopyFn(~previous, src.data(), dst, src.size());
}

std::uint32_t crc32c(std::span<const std::uint8_t> data) {
  return crc32c(data, 0);
}

namespace detail {

std::uint32_t crc32c_header(std::span<const std::uint8_t, kCrcHeaderBytes> bytes) {
#if defined(__x86_64__)
  return ~kUpdateHeader(~0u, bytes.data());
#else
  return ~kUpdate(~0u, bytes.data(), bytes.size());
#endif
}

}  // namespace detail

bool crc32c_available(Crc32cPath path) {
  return find_path(path) != nullptr;
}

std::uint32_t crc32c_via(Crc32cPath path, std::span<const std::uint8_t> data,
                         std::uint32_t previous) {
  const PathEntry* e = find_path(path);
  const UpdateFn update = e != nullptr ? e->update : &update_portable;
  return ~update(~previous, data.data(), data.size());
}

std::string_view to_string(Crc32cPath path) {
  switch (path) {
    case Crc32cPath::kPortable:
      return "portable";
    case Crc32cPath::kInstruction:
      return "instruction";
    case Crc32cPath::kThreeWay:
      return "three-way";
    case Crc32cPath::kFold:
      return "fold";
    case Crc32cPath::kInterleaved:
      return "fold+three-way";
  }
  return "?";
}

}  // namespace edgegrasp::protocol
