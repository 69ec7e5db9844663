#pragma once
// Codec v2's bundle (`.egc`, models/FORMAT.md section 5): one operating point as one file, the
// image encoder, the hyper-encoder h_a, the hyper-decoder h_s (three whole section 4 model files)
// and the 64 scale tables y is coded with. The edge (the v2 LATENT encoder) and the server (its
// v2 latent decoder) both parse it here; every rule is checked before the bytes are used and a
// refusal names the field. Self-contained on purpose (the model loader and the entropy tables
// only), so that it can move into a library both halves link.

#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>

#include "edgegrasp/entropy/coding_tables.hpp"
#include "edgegrasp/int8/model/model_file.hpp"
#include "edgegrasp/int8/result.hpp"

namespace edgegrasp::int8::codec {

// The header's constants.
inline constexpr std::array<std::uint8_t, 8> kBundleMagic = {'E', 'G', 'C', 'O', 'D', 'E', 'C', 0};
inline constexpr std::uint32_t kBundleVersion = 1;
inline constexpr std::uint32_t kBundleHeaderSize = 64;
inline constexpr std::uint32_t kBundleMaxSize = 16u * 1024u * 1024u;
// scale_levels: k = (v + 128) >> 2 needs exactly 64 tables (hyperprior.hpp's kScaleLevels).
inline constexpr std::uint32_t kBundleScaleLevels = 64;

struct CodecBundle {
  std::array<std::uint8_t, 8> model_id{};  // the bundle's id (HELLO's model_id), not the encoder's
  model::ModelFile encoder;                // format version 1, RGB input; latent C channels
  model::ModelFile hyper_encoder;          // h_a: version 2, int8 input of C channels, ẑ's ENTR
  model::ModelFile hyper_decoder;          // h_s: version 2, Z in, C out, CONV → D2S → CONV
  entropy::CodingTables scale_tables;      // table k = Laplace(0, b_k), k = 0 … 63
};

// The bundle, or the first rule it breaks (FORMAT.md section 5):
//   kTruncated        shorter than the 64-byte header, or a scale table record cut short
//   kBadMagic         magic is not "EGCODEC\0"
//   kBadVersion       bundle_version ≠ 1; an embedded file of the wrong format version
//   kBadHeaderSize    header_size ≠ 64
//   kSizeMismatch     total_size ≠ the file length, not a multiple of 4 or > 16 MiB; part sizes
//                     that are not multiples of 4 or do not add up to total_size
//   kCrcMismatch      crc32c over [24, total_size)
//   kModelIdMismatch  model_id is not the SHA-256 prefix of [32, total_size) (builds with OpenSSL)
//   kNonZeroPadding   reserved bytes or a table record's padding not zero
//   kFieldOutOfRange  scale_levels ≠ 64, an embedded file of the wrong input kind, channel
//                     counts that do not chain (encoder C = h_a in = h_s out, h_a out = h_s in),
//                     an invalid scale table
//   kBadGraph         h_s does not end CONV → D2S → CONV
//   kTrailingBytes    bytes after the last scale table inside scale_tables_size
//   and whatever load_model() refuses in an embedded file, its `where` prefixed with the part
//   ("bundle encoder: op 3 (CONV)"). `where` is "bundle header", "bundle encoder",
//   "bundle hyper_encoder", "bundle hyper_decoder" or "bundle scale table k".
Result<CodecBundle> parse_codec_bundle(std::span<const std::uint8_t> file);
// The same from a file; one that cannot be opened or read is kUnreadable, `where` the path.
Result<CodecBundle> load_codec_bundle_file(const std::string& path);

// True when `file` starts with the bundle magic (a model file starts with "EGMODEL\0").
bool looks_like_codec_bundle(std::span<const std::uint8_t> file) noexcept;

// Whether a model file at `path`, whose first bytes are `head`, is to be read as a bundle: the
// path ends ".egc" or the bytes start with the magic (anything else is an encoder file, v1). The
// edge app and the encode tool select codec v2 by it.
bool selects_codec_bundle(std::string_view path, std::span<const std::uint8_t> head) noexcept;

// HELLO's model_id for this bundle: its 8 id bytes read little-endian.
std::uint64_t wire_model_id(const CodecBundle& bundle) noexcept;

}  // namespace edgegrasp::int8::codec
