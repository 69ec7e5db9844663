#pragma once
// A codec v2 bundle (models/FORMAT.md section 5) assembled from its parts, byte for byte as
// training/codec/bundle.py writes it, and `reseal_codec_bundle` to make a mutated bundle's
// total_size, model_id and crc32c consistent again (so the check under test, not the CRC, is what
// refuses it). SHA-256 is computed here (a plain FIPS 180-4 implementation) so that the cross
// builds, which have no OpenSSL, still write the real id. Needs edgegrasp::protocol (CRC32C).

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "edgegrasp/protocol/crc32c.hpp"

namespace edgegrasp::test_support {

// SHA-256 of `data` (the digest's 32 bytes).
inline std::array<std::uint8_t, 32> sha256(std::span<const std::uint8_t> data) {
  static constexpr std::uint32_t kK[64] = {
      0x428a2f98, 0x71374491, 0xb5c0fbcf, 0xe9b5dba5, 0x3956c25b, 0x59f111f1, 0x923f82a4,
      0xab1c5ed5, 0xd807aa98, 0x12835b01, 0x243185be, 0x550c7dc3, 0x72be5d74, 0x80deb1fe,
      0x9bdc06a7, 0xc19bf174, 0xe49b69c1, 0xefbe4786, 0x0fc19dc6, 0x240ca1cc, 0x2de92c6f,
      0x4a7484aa, 0x5cb0a9dc, 0x76f988da, 0x983e5152, 0xa831c66d, 0xb00327c8, 0xbf597fc7,
      0xc6e00bf3, 0xd5a79147, 0x06ca6351, 0x14292967, 0x27b70a85, 0x2e1b2138, 0x4d2c6dfc,
      0x53380d13, 0x650a7354, 0x766a0abb, 0x81c2c92e, 0x92722c85, 0xa2bfe8a1, 0xa81a664b,
      0xc24b8b70, 0xc76c51a3, 0xd192e819, 0xd6990624, 0xf40e3585, 0x106aa070, 0x19a4c116,
      0x1e376c08, 0x2748774c, 0x34b0bcb5, 0x391c0cb3, 0x4ed8aa4a, 0x5b9cca4f, 0x682e6ff3,
      0x748f82ee, 0x78a5636f, 0x84c87814, 0x8cc70208, 0x90befffa, 0xa4506ceb, 0xbef9a3f7,
      0xc67178f2};
  std::uint32_t h[8] = {0x6a09e667, 0xbb67ae85, 0x3c6ef372, 0xa54ff53a,
                        0x510e527f, 0x9b05688c, 0x1f83d9ab, 0x5be0cd19};
  const auto rotr = [](std::uint32_t x, int n) { return (x >> n) | (x << (32 - n)); };
  std::vector<std::uint8_t> msg(data.begin(), data.end());
  const std::uint64_t bits = std::uint64_t{data.size()} * 8;
  msg.push_back(0x80);
  while (msg.size() % 64 != 56) msg.push_back(0);
  for (int i = 7; i >= 0; --i) msg.push_back(static_cast<std::uint8_t>(bits >> (8 * i)));
  for (std::size_t block = 0; block < msg.size(); block += 64) {
    std::uint32_t w[64];
    for (int i = 0; i < 16; ++i) {
      const std::uint8_t* p = msg.data() + block + 4 * static_cast<std::size_t>(i);
      w[i] = (std::uint32_t{p[0]} << 24) | (std::uint32_t{p[1]} << 16) |
             (std::uint32_t{p[2]} << 8) | p[3];
    }
    for (int i = 16; i < 64; ++i) {
      const std::uint32_t s0 = rotr(w[i - 15], 7) ^ rotr(w[i - 15], 18) ^ (w[i - 15] >> 3);
      const std::uint32_t s1 = rotr(w[i - 2], 17) ^ rotr(w[i - 2], 19) ^ (w[i - 2] >> 10);
      w[i] = w[i - 16] + s0 + w[i - 7] + s1;
    }
    std::uint32_t a = h[0], b = h[1], c = h[2], d = h[3], e = h[4], f = h[5], g = h[6], k = h[7];
    for (int i = 0; i < 64; ++i) {
      const std::uint32_t t1 =
          k + (rotr(e, 6) ^ rotr(e, 11) ^ rotr(e, 25)) + ((e & f) ^ (~e & g)) + kK[i] + w[i];
      const std::uint32_t t2 =
          (rotr(a, 2) ^ rotr(a, 13) ^ rotr(a, 22)) + ((a & b) ^ (a & c) ^ (b & c));
      k = g;
      g = f;
      f = e;
      e = d + t1;
      d = c;
      c = b;
      b = a;
      a = t1 + t2;
    }
    h[0] += a;
    h[1] += b;
    h[2] += c;
    h[3] += d;
    h[4] += e;
    h[5] += f;
    h[6] += g;
    h[7] += k;
  }
  std::array<std::uint8_t, 32> out{};
  for (std::size_t i = 0; i < 32; ++i) {
    out[i] = static_cast<std::uint8_t>(h[i / 4] >> (24 - 8 * (i % 4)));
  }
  return out;
}

inline void put_le32(std::vector<std::uint8_t>& b, std::size_t at, std::uint32_t v) {
  for (std::size_t i = 0; i < 4; ++i) b[at + i] = static_cast<std::uint8_t>(v >> (8 * i));
}

// Rewrites total_size (the vector's length), model_id and crc32c to match the contents.
inline void reseal_codec_bundle(std::vector<std::uint8_t>& b) {
  put_le32(b, 16, static_cast<std::uint32_t>(b.size()));
  const auto digest = sha256(std::span(b).subspan(32));
  for (std::size_t i = 0; i < 8; ++i) b[24 + i] = digest[i];
  put_le32(b, 20, protocol::crc32c(std::span(b).subspan(24)));
}

// The bundle of the three model files (whole .egm files) and the scale tables (`scale_levels`
// ENTR records back to back, e.g. tests/data/entropy/indexed/tables.bin).
inline std::vector<std::uint8_t> assemble_codec_bundle(std::span<const std::uint8_t> encoder,
                                                       std::span<const std::uint8_t> h_a,
                                                       std::span<const std::uint8_t> h_s,
                                                       std::span<const std::uint8_t> tables,
                                                       std::uint32_t scale_levels = 64) {
  std::vector<std::uint8_t> b(64, 0);
  const char magic[8] = {'E', 'G', 'C', 'O', 'D', 'E', 'C', 0};
  for (std::size_t i = 0; i < 8; ++i) b[i] = static_cast<std::uint8_t>(magic[i]);
  put_le32(b, 8, 1);
  put_le32(b, 12, 64);
  put_le32(b, 32, static_cast<std::uint32_t>(encoder.size()));
  put_le32(b, 36, static_cast<std::uint32_t>(h_a.size()));
  put_le32(b, 40, static_cast<std::uint32_t>(h_s.size()));
  put_le32(b, 44, scale_levels);
  put_le32(b, 48, static_cast<std::uint32_t>(tables.size()));
  for (const auto part : {encoder, h_a, h_s, tables}) b.insert(b.end(), part.begin(), part.end());
  reseal_codec_bundle(b);
  return b;
}

}  // namespace edgegrasp::test_support
