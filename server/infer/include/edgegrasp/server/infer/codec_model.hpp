#pragma once
// What the server needs of a codec operating point, v1 or v2, by the file's magic:
// - v1, an edge model file (models/FORMAT.md §4): the model id, the latent shape rule and y's
//   per-channel entropy tables. The ops are the edge's business; the server checks the whole
//   file's CRC and reads the header and the ENTR section only.
// - v2, a codec bundle (`.egc`, FORMAT.md §5): the bundle's id and the encoder's latent shape
//   rule and Δ, plus the integer hyper path (h_a's ẑ tables, h_s, the 64 scale tables) that
//   decodes a v2 stream exactly as the edge does (latent_decoder_v2.hpp).
#include <cstdint>
#include <memory>
#include <span>
#include <string>

#include "edgegrasp/entropy/coding_tables.hpp"

namespace edgegrasp::server::infer {

// Which latent bitstream a model's robots send (FRAME LATENT `data`, SPEC.md §5.3).
enum class CodecVersion : std::uint8_t {
  kV1 = 1,  // y alone, coded with the model file's per-channel tables
  kV2 = 2,  // the v2 header, ẑ, then y coded with the scale tables h_s(ẑ) picks
};
constexpr const char* to_string(CodecVersion v) {
  return v == CodecVersion::kV2 ? "v2" : "v1";
}

// A v2 bundle's integer hyper path, opaque here: defined where the integer runtime is used
// (latent_decoder_v2.cpp), so that no other server file sees the int8 runtime's types.
struct HyperModel;

struct CodecModel {
  std::uint64_t model_id = 0;  // the 8 id bytes read little-endian, as HELLO carries it
  std::uint16_t downsample = 0;
  std::uint16_t latent_channels = 0;
  std::uint8_t pad_rule = 0;
  CodecVersion version = CodecVersion::kV1;
  entropy::CodingTables tables;  // v1: y's per-channel tables; v2: empty (h_s picks y's tables)
  float latent_step = 0.0f;      // v2: the encoder's Δ (FRAME.scale); v1: not read, 0
  std::shared_ptr<const HyperModel> hyper;  // v2 only
};

// Either kind, by its magic ("EGMODEL\0" v1, "EGCODEC\0" v2). Throws std::runtime_error naming
// the field for anything §4 (v1: magic, version, sizes, CRC, section walk, ENTR tables) or §5
// (v2: the bundle parser's every rule, embedded files included) refuses.
CodecModel parse_codec_model(std::span<const std::uint8_t> file);
CodecModel load_codec_model(const std::string& path);

// The v2 half of parse_codec_model (latent_decoder_v2.cpp): a bundle, or std::runtime_error
// "codec bundle: <where>: <what>" with the parser's own words.
CodecModel parse_codec_bundle(std::span<const std::uint8_t> file);
bool looks_like_codec_bundle(std::span<const std::uint8_t> file) noexcept;

}  // namespace edgegrasp::server::infer
