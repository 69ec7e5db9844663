#include "edgegrasp/int8/codec/codec_bundle.hpp"

#include <algorithm>
#include <cstring>
#include <fstream>
#include <iterator>
#include <variant>
#include <vector>

#include "edgegrasp/int8/model/model_loader.hpp"
#include "edgegrasp/protocol/crc32c.hpp"

#if EDGEGRASP_INT8_HAVE_OPENSSL
#include <openssl/sha.h>
#endif

namespace edgegrasp::int8::codec {
namespace {

constexpr const char* kHeader = "bundle header";

std::string num(std::uint64_t v) {
  return std::to_string(v);
}

std::uint32_t le32(std::span<const std::uint8_t> b, std::size_t at) noexcept {
  return static_cast<std::uint32_t>(b[at]) | (static_cast<std::uint32_t>(b[at + 1]) << 8) |
         (static_cast<std::uint32_t>(b[at + 2]) << 16) |
         (static_cast<std::uint32_t>(b[at + 3]) << 24);
}

// One embedded model file, loaded by the model loader; its refusal keeps its code, `where` names
// the part.
Result<model::ModelFile> load_part(std::span<const std::uint8_t> bytes, const std::string& part) {
  auto m = model::load_model(bytes);
  if (!m) {
    const Error& e = m.error();
    return Error{e.code, part + (e.where.empty() ? "" : ": " + e.where), e.message};
  }
  return m;
}

// The part's format version and input kind as section 5 requires.
Result<void> check_kind(const model::ModelFile& m, const std::string& part, std::uint32_t version,
                        model::InputKind kind) {
  if (m.format_version != version) {
    return Error{ErrorCode::kBadVersion, part,
                 "format_version " + num(m.format_version) + ", expected " + num(version)};
  }
  if (m.input_kind != kind) {
    return Error{ErrorCode::kFieldOutOfRange, part,
                 "input_kind " + num(static_cast<std::uint16_t>(m.input_kind)) + ", expected " +
                     num(static_cast<std::uint16_t>(kind))};
  }
  return {};
}

// `levels` ENTR records (FORMAT.md section 4's layout) filling `bytes` exactly.
Result<entropy::CodingTables> parse_scale_tables(std::span<const std::uint8_t> bytes,
                                                 std::uint32_t levels) {
  std::vector<std::vector<std::uint16_t>> freqs(levels);
  std::vector<entropy::ChannelTableView> views(levels);
  std::size_t at = 0;
  for (std::uint32_t k = 0; k < levels; ++k) {
    const std::string where = "bundle scale table " + num(k);
    if (bytes.size() - at < 8) {
      return Error{ErrorCode::kTruncated, where, "truncated reading min_c/n_c"};
    }
    const auto min_c = static_cast<std::int32_t>(le32(bytes, at));
    const std::uint32_t n_c = le32(bytes, at + 4);
    at += 8;
    if (min_c < -128 || min_c > 127) {
      return Error{ErrorCode::kFieldOutOfRange, where,
                   "min_c " + std::to_string(min_c) + " outside [-128, 127]"};
    }
    if (n_c < 1 || n_c > static_cast<std::uint32_t>(128 - min_c)) {
      return Error{
          ErrorCode::kFieldOutOfRange, where,
          "n_c " + num(n_c) + " outside [1, " + num(static_cast<std::uint32_t>(128 - min_c)) + "]"};
    }
    const std::size_t record = (2 * (std::size_t{n_c} + 1) + 3) / 4 * 4;
    if (bytes.size() - at < record) {
      return Error{ErrorCode::kTruncated, where, "truncated reading freq"};
    }
    freqs[k].resize(n_c + 1);
    for (std::uint32_t i = 0; i <= n_c; ++i) {
      freqs[k][i] = static_cast<std::uint16_t>(bytes[at + 2 * i] | (bytes[at + 2 * i + 1] << 8));
    }
    for (std::size_t p = 2 * (std::size_t{n_c} + 1); p < record; ++p) {
      if (bytes[at + p] != 0) {
        return Error{ErrorCode::kNonZeroPadding, where, "non-zero padding after freq"};
      }
    }
    at += record;
    const entropy::ChannelTableView view{min_c, freqs[k]};
    if (const entropy::Error e = entropy::validate_channel_table(view); e != entropy::Error::kOk) {
      return Error{ErrorCode::kFieldOutOfRange, where, std::string(entropy::to_string(e))};
    }
    views[k] = view;
  }
  if (at != bytes.size()) {
    return Error{ErrorCode::kTrailingBytes, "bundle scale tables",
                 num(bytes.size() - at) + " bytes after the last table"};
  }
  entropy::CodingTables tables;
  const entropy::TableStatus st = tables.assign(views);
  if (st.error != entropy::Error::kOk) {
    return Error{ErrorCode::kFieldOutOfRange, "bundle scale table " + num(st.channel),
                 std::string(entropy::to_string(st.error))};
  }
  return tables;
}

}  // namespace

bool looks_like_codec_bundle(std::span<const std::uint8_t> file) noexcept {
  return file.size() >= kBundleMagic.size() &&
         std::equal(kBundleMagic.begin(), kBundleMagic.end(), file.begin());
}

bool selects_codec_bundle(std::string_view path, std::span<const std::uint8_t> head) noexcept {
  return path.ends_with(".egc") || looks_like_codec_bundle(head);
}

std::uint64_t wire_model_id(const CodecBundle& bundle) noexcept {
  std::uint64_t id = 0;
  for (std::size_t i = 0; i < bundle.model_id.size(); ++i) {
    id |= std::uint64_t{bundle.model_id[i]} << (8 * i);
  }
  return id;
}

Result<CodecBundle> parse_codec_bundle(std::span<const std::uint8_t> file) {
  const auto refuse = [](ErrorCode code, std::string message) {
    return Error{code, kHeader, std::move(message)};
  };
  if (file.size() < kBundleHeaderSize) {
    return refuse(ErrorCode::kTruncated,
                  "file of " + num(file.size()) + " bytes is shorter than 64");
  }
  if (!looks_like_codec_bundle(file)) {
    return refuse(ErrorCode::kBadMagic, "magic is not \"EGCODEC\\0\"");
  }
  const std::uint32_t version = le32(file, 8);
  if (version != kBundleVersion) {
    return refuse(ErrorCode::kBadVersion,
                  "bundle_version " + num(version) + " unsupported (this loader reads 1)");
  }
  const std::uint32_t header_size = le32(file, 12);
  if (header_size != kBundleHeaderSize) {
    return refuse(ErrorCode::kBadHeaderSize, "header_size " + num(header_size) + " != 64");
  }
  const std::uint32_t total = le32(file, 16);
  if (total != file.size()) {
    return refuse(ErrorCode::kSizeMismatch,
                  "total_size " + num(total) + " != file length " + num(file.size()));
  }
  if (total % 4 != 0 || total > kBundleMaxSize) {
    return refuse(ErrorCode::kSizeMismatch,
                  "total_size " + num(total) + " not a multiple of 4 in [64, 16777216]");
  }
  if (protocol::crc32c(file.subspan(24)) != le32(file, 20)) {
    return refuse(ErrorCode::kCrcMismatch, "crc32c mismatch (corrupted file)");
  }
  CodecBundle b;
  std::memcpy(b.model_id.data(), file.data() + 24, 8);
#if EDGEGRASP_INT8_HAVE_OPENSSL
  std::uint8_t digest[SHA256_DIGEST_LENGTH];
  SHA256(file.data() + 32, file.size() - 32, digest);
  if (std::memcmp(digest, b.model_id.data(), 8) != 0) {
    return refuse(ErrorCode::kModelIdMismatch,
                  "model_id is not the SHA-256 prefix of bytes [32, total_size)");
  }
#endif
  struct Part {
    const char* field;
    std::uint32_t size;
  };
  const std::array<Part, 4> parts = {
      Part{"encoder_size", le32(file, 32)}, Part{"hyper_encoder_size", le32(file, 36)},
      Part{"hyper_decoder_size", le32(file, 40)}, Part{"scale_tables_size", le32(file, 48)}};
  std::uint64_t sum = kBundleHeaderSize;
  for (const Part& p : parts) {
    if (p.size % 4 != 0) {
      return refuse(ErrorCode::kSizeMismatch,
                    std::string(p.field) + " " + num(p.size) + " not a multiple of 4");
    }
    sum += p.size;
  }
  if (sum != total) {
    return refuse(ErrorCode::kSizeMismatch,
                  "64 + encoder_size + hyper_encoder_size + hyper_decoder_size + "
                  "scale_tables_size = " +
                      num(sum) + " != total_size " + num(total));
  }
  const std::uint32_t levels = le32(file, 44);
  if (levels != kBundleScaleLevels) {
    return refuse(ErrorCode::kFieldOutOfRange, "scale_levels " + num(levels) + " != 64");
  }
  for (std::size_t i = 52; i < kBundleHeaderSize; ++i) {
    if (file[i] != 0) return refuse(ErrorCode::kNonZeroPadding, "reserved bytes [52, 64) not 0");
  }

  std::size_t at = kBundleHeaderSize;
  const auto next = [&](std::uint32_t size) {
    const auto s = file.subspan(at, size);
    at += size;
    return s;
  };
  auto enc = load_part(next(parts[0].size), "bundle encoder");
  if (!enc) return enc.error();
  auto ha = load_part(next(parts[1].size), "bundle hyper_encoder");
  if (!ha) return ha.error();
  auto hs = load_part(next(parts[2].size), "bundle hyper_decoder");
  if (!hs) return hs.error();
  if (auto k =
          check_kind(*enc, "bundle encoder", model::kFormatVersion, model::InputKind::kRgbImage);
      !k) {
    return k.error();
  }
  if (auto k = check_kind(*ha, "bundle hyper_encoder", model::kFormatVersion2,
                          model::InputKind::kInt8Tensor);
      !k) {
    return k.error();
  }
  if (auto k = check_kind(*hs, "bundle hyper_decoder", model::kFormatVersion2,
                          model::InputKind::kInt8Tensor);
      !k) {
    return k.error();
  }
  const std::uint32_t c = enc->latent_channels();
  if (ha->in_channels != c) {
    return Error{
        ErrorCode::kFieldOutOfRange, "bundle hyper_encoder",
        "in_channels " + num(ha->in_channels) + " != the encoder's latent_channels " + num(c)};
  }
  if (hs->in_channels != ha->latent_channels()) {
    return Error{ErrorCode::kFieldOutOfRange, "bundle hyper_decoder",
                 "in_channels " + num(hs->in_channels) +
                     " != the hyper-encoder's latent_channels " + num(ha->latent_channels())};
  }
  if (hs->latent_channels() != c) {
    return Error{ErrorCode::kFieldOutOfRange, "bundle hyper_decoder",
                 "latent_channels " + num(hs->latent_channels()) +
                     " != the encoder's latent_channels " + num(c)};
  }
  const std::size_t n = hs->ops.size();
  const auto* last = std::get_if<model::ConvOp>(&hs->ops[n - 1]);
  const auto* d2s = n >= 3 ? std::get_if<model::DepthToSpaceOp>(&hs->ops[n - 2]) : nullptr;
  const auto* before = n >= 3 ? std::get_if<model::ConvOp>(&hs->ops[n - 3]) : nullptr;
  if (last == nullptr || d2s == nullptr || before == nullptr ||
      d2s->in_tensor != before->out_tensor || last->in_tensor != d2s->out_tensor) {
    return Error{ErrorCode::kBadGraph, "bundle hyper_decoder",
                 "the last ops are not CONV -> D2S -> CONV"};
  }
  auto tables = parse_scale_tables(next(parts[3].size), levels);
  if (!tables) return tables.error();

  b.encoder = std::move(enc).value();
  b.hyper_encoder = std::move(ha).value();
  b.hyper_decoder = std::move(hs).value();
  b.scale_tables = std::move(tables).value();
  return b;
}

Result<CodecBundle> load_codec_bundle_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in.is_open()) return Error{ErrorCode::kUnreadable, path, "cannot be opened"};
  const std::vector<std::uint8_t> bytes{std::istreambuf_iterator<char>(in),
                                        std::istreambuf_iterator<char>()};
  if (in.bad()) return Error{ErrorCode::kUnreadable, path, "cannot be read"};
  return parse_codec_bundle(bytes);
}

}  // namespace edgegrasp::int8::codec
