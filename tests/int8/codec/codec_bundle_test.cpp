// The codec v2 bundle (models/FORMAT.md section 5): the golden parts assembled as the section
// lays them out parse into the same model files and scale tables, and every refusal the section
// lists is made, with its code and the field named, on a mutation of that valid bundle (resealed
// where the check under test comes after the CRC).
#include "edgegrasp/int8/codec/codec_bundle.hpp"

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "edgegrasp/int8/codec/hyperprior.hpp"
#include "edgegrasp/int8/model/model_loader.hpp"
#include "edgegrasp/test_support/codec_bundle_bytes.hpp"
#include "edgegrasp/test_support/codec_v2_files.hpp"

namespace edgegrasp::int8::codec {
namespace {

using Bytes = std::vector<std::uint8_t>;
using test_support::put_le32;
using test_support::reseal_codec_bundle;

std::uint32_t get32(const Bytes& b, std::size_t at) {
  return static_cast<std::uint32_t>(b[at]) | (static_cast<std::uint32_t>(b[at + 1]) << 8) |
         (static_cast<std::uint32_t>(b[at + 2]) << 16) |
         (static_cast<std::uint32_t>(b[at + 3]) << 24);
}

model::ModelFile load(const Bytes& b) {
  auto m = model::load_model(b);
  if (!m) throw std::runtime_error("golden part refused: " + m.error().describe());
  return std::move(m).value();
}

class CodecBundleTest : public ::testing::Test {
 protected:
  Bytes encoder = test_support::read_file(test_support::golden_dir() + "random_model.egm");
  Bytes h_a = test_support::read_file(test_support::codec_v2_dir() + "hyper_encoder.egm");
  Bytes h_s = test_support::read_file(test_support::codec_v2_dir() + "hyper_decoder.egm");
  Bytes tables = test_support::golden_scale_tables_bytes();
  Bytes valid = test_support::assemble_codec_bundle(encoder, h_a, h_s, tables);

  // Offsets of the parts in `valid`.
  std::size_t h_a_at() const { return 64 + encoder.size(); }
  std::size_t tables_at() const { return 64 + encoder.size() + h_a.size() + h_s.size(); }

  static void expect_refused(const Bytes& b, ErrorCode code, const std::string& where,
                             const std::string& message_part) {
    const auto r = parse_codec_bundle(b);
    ASSERT_FALSE(r) << "accepted; expected " << to_string(code) << " at " << where;
    EXPECT_EQ(r.error().code, code) << r.error().describe();
    EXPECT_EQ(r.error().where, where) << r.error().describe();
    EXPECT_NE(r.error().message.find(message_part), std::string::npos) << r.error().describe();
  }
};

TEST_F(CodecBundleTest, ValidBundle_ParsesIntoItsParts) {
  const auto r = parse_codec_bundle(valid);
  ASSERT_TRUE(r) << r.error().describe();
  EXPECT_EQ(r->encoder.model_id, load(encoder).model_id);
  EXPECT_EQ(r->hyper_encoder.model_id, load(h_a).model_id);
  EXPECT_EQ(r->hyper_decoder.model_id, load(h_s).model_id);
  EXPECT_EQ(r->encoder.latent_channels(), 64u);
  EXPECT_EQ(r->hyper_encoder.latent_channels(), 32u);
  EXPECT_EQ(r->hyper_decoder.latent_channels(), 64u);
  ASSERT_EQ(r->scale_tables.channels(), kScaleLevels);
  // Table 0 is the narrowest Laplace, the last the widest.
  EXPECT_LT(r->scale_tables.channel(0).n, r->scale_tables.channel(kScaleLevels - 1).n);
  // The id: the SHA-256 prefix of [32, total_size), HELLO's u64 read little-endian.
  const auto digest = test_support::sha256(std::span(valid).subspan(32));
  for (std::size_t i = 0; i < 8; ++i) EXPECT_EQ(r->model_id[i], digest[i]);
  std::uint64_t wire = 0;
  for (std::size_t i = 0; i < 8; ++i) wire |= std::uint64_t{digest[i]} << (8 * i);
  EXPECT_EQ(wire_model_id(*r), wire);
  EXPECT_NE(r->model_id, r->encoder.model_id);  // the bundle's id, not the encoder's
}

// bundle.egc (training/codec/bundle.py) is byte for byte the parts assembled here, and its id is
// the one vectors.json gives.
TEST_F(CodecBundleTest, GoldenBundle_IsTheAssemblyOfItsPartsWithItsId) {
  const Bytes golden = test_support::golden_bundle_bytes();
  EXPECT_EQ(golden, valid);
  const auto r = parse_codec_bundle(golden);
  ASSERT_TRUE(r) << r.error().describe();
  std::string hex;
  for (const std::uint8_t byte : r->model_id) {
    static constexpr char kDigits[] = "0123456789abcdef";
    hex += kDigits[byte >> 4];
    hex += kDigits[byte & 15];
  }
  EXPECT_EQ(hex, test_support::golden_bundle_id_hex());
  const auto from_file = load_codec_bundle_file(test_support::codec_v2_dir() + "bundle.egc");
  ASSERT_TRUE(from_file) << from_file.error().describe();
  EXPECT_EQ(from_file->model_id, r->model_id);
}

TEST_F(CodecBundleTest, Magic_TellsABundleFromAModelFile) {
  EXPECT_TRUE(looks_like_codec_bundle(valid));
  EXPECT_FALSE(looks_like_codec_bundle(encoder));
  EXPECT_FALSE(looks_like_codec_bundle(std::span(valid).first(7)));
  EXPECT_FALSE(looks_like_codec_bundle({}));
}

TEST_F(CodecBundleTest, Header_RefusesEachBrokenField) {
  expect_refused(Bytes(valid.begin(), valid.begin() + 63), ErrorCode::kTruncated, "bundle header",
                 "shorter than 64");
  expect_refused(encoder, ErrorCode::kBadMagic, "bundle header", "magic");
  Bytes b = valid;
  put_le32(b, 8, 2);
  expect_refused(b, ErrorCode::kBadVersion, "bundle header", "bundle_version 2");
  b = valid;
  put_le32(b, 12, 48);
  expect_refused(b, ErrorCode::kBadHeaderSize, "bundle header", "header_size 48");
  b = valid;
  put_le32(b, 16, static_cast<std::uint32_t>(valid.size() + 4));
  expect_refused(b, ErrorCode::kSizeMismatch, "bundle header", "total_size");
  b = valid;
  b.push_back(0);
  b.push_back(0);  // a length that is not a multiple of 4, total_size agreeing
  reseal_codec_bundle(b);
  expect_refused(b, ErrorCode::kSizeMismatch, "bundle header", "multiple of 4");
  b = valid;
  b[tables_at() + 10] ^= 1;
  expect_refused(b, ErrorCode::kCrcMismatch, "bundle header", "crc32c");
  if (model::verifies_model_id()) {
    b = valid;
    b[24] ^= 1;
    put_le32(b, 20, protocol::crc32c(std::span(b).subspan(24)));
    expect_refused(b, ErrorCode::kModelIdMismatch, "bundle header", "model_id");
  }
  b = valid;
  put_le32(b, 44, 63);
  reseal_codec_bundle(b);
  expect_refused(b, ErrorCode::kFieldOutOfRange, "bundle header", "scale_levels 63");
  for (std::size_t at = 52; at < 64; at += 5) {
    b = valid;
    b[at] = 1;
    reseal_codec_bundle(b);
    expect_refused(b, ErrorCode::kNonZeroPadding, "bundle header", "reserved");
  }
}

TEST_F(CodecBundleTest, PartSizes_MustAddUpToTotalSize) {
  for (const std::size_t field : {32u, 36u, 40u, 48u}) {
    Bytes b = valid;
    put_le32(b, field, get32(b, field) + 4);
    reseal_codec_bundle(b);
    expect_refused(b, ErrorCode::kSizeMismatch, "bundle header", "!= total_size");
    b = valid;
    put_le32(b, field, get32(b, field) - 2);
    reseal_codec_bundle(b);
    expect_refused(b, ErrorCode::kSizeMismatch, "bundle header", "not a multiple of 4");
  }
  // Four bytes moved from h_a to h_s: the sizes add up, h_a's own loader refuses it.
  Bytes b = valid;
  put_le32(b, 36, get32(b, 36) - 4);
  put_le32(b, 40, get32(b, 40) + 4);
  reseal_codec_bundle(b);
  expect_refused(b, ErrorCode::kSizeMismatch, "bundle hyper_encoder: header", "total_size");
}

TEST_F(CodecBundleTest, EmbeddedFiles_RefusedByTheirOwnLoaderOrKind) {
  Bytes b = valid;
  b[h_a_at() + 100] ^= 1;  // inside h_a: its own CRC breaks, the bundle's is resealed
  reseal_codec_bundle(b);
  expect_refused(b, ErrorCode::kCrcMismatch, "bundle hyper_encoder: header", "crc32c");
  // A v2 hyper network as the encoder, the v1 encoder as a hyper network.
  expect_refused(test_support::assemble_codec_bundle(h_a, h_a, h_s, tables), ErrorCode::kBadVersion,
                 "bundle encoder", "format_version 2, expected 1");
  expect_refused(test_support::assemble_codec_bundle(encoder, encoder, h_s, tables),
                 ErrorCode::kBadVersion, "bundle hyper_encoder", "format_version 1, expected 2");
  expect_refused(test_support::assemble_codec_bundle(encoder, h_a, encoder, tables),
                 ErrorCode::kBadVersion, "bundle hyper_decoder", "format_version 1, expected 2");
}

TEST_F(CodecBundleTest, ChannelCounts_MustChain) {
  // h_s (32 in) as h_a: the encoder's 64 channels do not feed it.
  expect_refused(test_support::assemble_codec_bundle(encoder, h_s, h_s, tables),
                 ErrorCode::kFieldOutOfRange, "bundle hyper_encoder",
                 "in_channels 32 != the encoder's latent_channels 64");
  // h_a (64 in) as h_s: ẑ's 32 channels do not feed it.
  expect_refused(test_support::assemble_codec_bundle(encoder, h_a, h_a, tables),
                 ErrorCode::kFieldOutOfRange, "bundle hyper_decoder",
                 "in_channels 64 != the hyper-encoder's latent_channels 32");
}

TEST_F(CodecBundleTest, ScaleTables_RefusesAnInvalidRecord) {
  const std::size_t t0 = tables_at();
  // Record 0's first frequency + 1: the sum is no longer 65 536.
  Bytes b = valid;
  b[t0 + 8] = static_cast<std::uint8_t>(b[t0 + 8] + 1);
  reseal_codec_bundle(b);
  expect_refused(b, ErrorCode::kFieldOutOfRange, "bundle scale table 0", "sum");
  b = valid;
  put_le32(b, t0 + 4, 0);  // n_c 0
  reseal_codec_bundle(b);
  expect_refused(b, ErrorCode::kFieldOutOfRange, "bundle scale table 0", "n_c 0");
  b = valid;
  put_le32(b, t0, static_cast<std::uint32_t>(-129));
  reseal_codec_bundle(b);
  expect_refused(b, ErrorCode::kFieldOutOfRange, "bundle scale table 0", "min_c -129");
  // A frequency of 0 (the next one takes its mass, so only the zero is wrong).
  b = valid;
  const std::uint32_t f0 = get32(b, t0 + 8) & 0xFFFFu;
  const std::uint32_t f1 = get32(b, t0 + 8) >> 16;
  b[t0 + 8] = b[t0 + 9] = 0;
  b[t0 + 10] = static_cast<std::uint8_t>(f0 + f1);
  b[t0 + 11] = static_cast<std::uint8_t>((f0 + f1) >> 8);
  reseal_codec_bundle(b);
  expect_refused(b, ErrorCode::kFieldOutOfRange, "bundle scale table 0", "zero");

  // Padding: the golden records all have n_c + 1 even (−R … R), so record 0 is replaced by one of
  // n_c = 2 (three frequencies, two padding bytes): valid with zero padding, refused otherwise.
  const std::size_t record0 = 8 + (2 * (get32(tables, 4) + 1) + 3) / 4 * 4;
  const auto with_record0 = [&](std::uint8_t pad) {
    Bytes t = {0xFF, 0xFF, 0xFF, 0xFF, 2, 0, 0, 0};  // min_c −1, n_c 2
    for (const std::uint32_t f : {20000u, 20000u, 25536u}) {
      t.push_back(static_cast<std::uint8_t>(f));
      t.push_back(static_cast<std::uint8_t>(f >> 8));
    }
    t.push_back(0);
    t.push_back(pad);
    t.insert(t.end(), tables.begin() + static_cast<std::ptrdiff_t>(record0), tables.end());
    return test_support::assemble_codec_bundle(encoder, h_a, h_s, t);
  };
  const auto padded = parse_codec_bundle(with_record0(0));
  ASSERT_TRUE(padded) << padded.error().describe();
  EXPECT_EQ(padded->scale_tables.channel(0).n, 2u);
  expect_refused(with_record0(1), ErrorCode::kNonZeroPadding, "bundle scale table 0", "padding");

  // Four bytes more than the 64 records (scale_tables_size agreeing), and four fewer.
  Bytes more = test_support::assemble_codec_bundle(encoder, h_a, h_s, [&] {
    Bytes t = tables;
    t.insert(t.end(), 4, 0);
    return t;
  }());
  expect_refused(more, ErrorCode::kTrailingBytes, "bundle scale tables", "4 bytes");
  Bytes fewer = test_support::assemble_codec_bundle(encoder, h_a, h_s,
                                                    std::span(tables).first(tables.size() - 4));
  expect_refused(fewer, ErrorCode::kTruncated, "bundle scale table 63", "truncated");
}

TEST_F(CodecBundleTest, LoadFile_NamesAnUnreadablePath) {
  const auto r = load_codec_bundle_file("/nonexistent/codec_0.egc");
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, ErrorCode::kUnreadable);
  EXPECT_EQ(r.error().where, "/nonexistent/codec_0.egc");
}

}  // namespace
}  // namespace edgegrasp::int8::codec
