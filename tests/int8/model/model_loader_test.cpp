// The loader refuses each broken rule of models/FORMAT.md section 4 with the right error and a
// message naming the field. Mutations are "resealed" (model id and CRC recomputed) so that the
// check under test, not the CRC, is what refuses them.
#include "edgegrasp/int8/model/model_loader.hpp"

#include <gtest/gtest.h>

#include <cstring>

#include "edgegrasp/protocol/crc32c.hpp"
#include "edgegrasp/test_support/golden_files.hpp"

#if EDGEGRASP_TEST_HAVE_OPENSSL
#include <openssl/sha.h>
#endif

namespace edgegrasp::int8::model {
namespace {

using Bytes = std::vector<std::uint8_t>;

Bytes golden() {
  return test_support::read_file(test_support::golden_dir() + "random_model.egm");
}

void put32(Bytes& b, std::size_t off, std::uint32_t v) {
  for (int i = 0; i < 4; ++i)
    b[off + static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(v >> (8 * i));
}
std::uint32_t get32(const Bytes& b, std::size_t off) {
  std::uint32_t v = 0;
  for (int i = 3; i >= 0; --i) v = (v << 8) | b[off + static_cast<std::size_t>(i)];
  return v;
}

// Rewrites total_size, model_id and crc32c to match the (mutated) contents.
void reseal(Bytes& b) {
  put32(b, 16, static_cast<std::uint32_t>(b.size()));
#if EDGEGRASP_TEST_HAVE_OPENSSL
  std::uint8_t digest[SHA256_DIGEST_LENGTH];
  SHA256(b.data() + 32, b.size() - 32, digest);
  std::memcpy(b.data() + 24, digest, 8);
#endif
  put32(b, 20, protocol::crc32c(std::span(b).subspan(24)));
}

// File offset of section `index` (0 = TNSR, 1.. = ops, last = ENTR).
std::size_t section(const Bytes& b, std::size_t index) {
  std::size_t pos = 48;
  for (std::size_t i = 0; i < index; ++i) pos += 8 + get32(b, pos + 4);
  return pos;
}

Result<ModelFile> load(const Bytes& b) {
  return load_model(b);
}

void expect_refused(const Bytes& b, ErrorCode e, const std::string& where,
                    const std::string& what) {
  const Result<ModelFile> r = load(b);
  ASSERT_FALSE(r.ok());
  const Error& err = r.error();
  EXPECT_EQ(err.code, e) << err.describe();
  EXPECT_NE(err.where.find(where), std::string::npos) << err.describe();
  EXPECT_NE(err.message.find(what), std::string::npos) << err.describe();
}

TEST(ModelLoader, GoldenModel_Loads) {
  const Result<ModelFile> r = load(golden());
  ASSERT_TRUE(r) << r.error().describe();
  EXPECT_EQ(r->ops.size(), 12u);  // 2 convs, 3 × (conv, conv, add), latent conv
  EXPECT_EQ(r->tensors.size(), 13u);
  EXPECT_EQ(r->pad_rule, PadRule::kReplicateToMultiple);
  const auto& first = std::get<ConvOp>(r->ops[0]);
  EXPECT_EQ(first.params.k_h, 4);
  EXPECT_EQ(first.params.stride_h, 4);
  EXPECT_EQ(first.params.in_zp, -128);
  EXPECT_EQ(first.params.activation, kernels::Activation::kLeakyRelu);
}

TEST(ModelLoader, Header_EachFieldRefusedByName) {
  const Bytes good = golden();
  Bytes b = good;
  b[0] = 'X';
  expect_refused(b, ErrorCode::kBadMagic, "header", "magic");
  b = good;
  put32(b, 8, 2);
  expect_refused(b, ErrorCode::kBadVersion, "header", "format_version 2");
  b = good;
  put32(b, 12, 44);
  expect_refused(b, ErrorCode::kBadHeaderSize, "header", "header_size 44");
  b = good;
  put32(b, 16, static_cast<std::uint32_t>(b.size() + 4));
  expect_refused(b, ErrorCode::kSizeMismatch, "header", "total_size");
  b = good;
  b[40] = 2;  // pad_rule
  reseal(b);
  expect_refused(b, ErrorCode::kFieldOutOfRange, "header", "pad_rule");
  b = good;
  b[46] = 1;  // reserved
  reseal(b);
  expect_refused(b, ErrorCode::kNonZeroPadding, "header", "reserved");
  b = good;
  b[36] = 4;  // in_channels
  reseal(b);
  expect_refused(b, ErrorCode::kFieldOutOfRange, "header", "in_channels");
}

TEST(ModelLoader, CorruptedByte_IsACrcMismatch) {
  Bytes b = golden();
  b[b.size() / 2] ^= 0x10;
  expect_refused(b, ErrorCode::kCrcMismatch, "header", "crc32c");
}

TEST(ModelLoader, WrongModelId_IsRefusedWhereVerified) {
  if (!verifies_model_id()) GTEST_SKIP() << "no OpenSSL in this build: model_id not verified";
  Bytes b = golden();
  b[24] ^= 1;
  put32(b, 20, protocol::crc32c(std::span(b).subspan(24)));
  expect_refused(b, ErrorCode::kModelIdMismatch, "header", "model_id");
}

TEST(ModelLoader, ConvFields_EachRefusedByName) {
  const Bytes good = golden();
  const std::size_t op0 = section(good, 1) + 8;  // payload of op 0: conv 4×4/4, 3 → 96, LEAKY
  const std::size_t n_weights = 96 * 4 * 4 * 3;
  const std::size_t bias = op0 + 40 + n_weights;
  const std::size_t mult = bias + 4 * 96;
  const std::size_t shift = mult + 4 * 96;
  Bytes b = good;
  b[op0 + 8] = 17;  // k_h
  reseal(b);
  expect_refused(b, ErrorCode::kFieldOutOfRange, "op 0 (CONV)", "k_h 17");
  b = good;
  b[op0 + 10] = 0;  // stride_h
  reseal(b);
  expect_refused(b, ErrorCode::kFieldOutOfRange, "op 0 (CONV)", "stride_h 0");
  b = good;
  b[op0 + 12] = 4;  // pad_top = k_h
  reseal(b);
  expect_refused(b, ErrorCode::kFieldOutOfRange, "op 0 (CONV)", "pad_top 4");
  b = good;
  b[op0 + 40 + 5] = 0x80;  // weight −128
  reseal(b);
  expect_refused(b, ErrorCode::kFieldOutOfRange, "op 0 (CONV)", "weights[5]");
  b = good;
  put32(b, mult + 4 * 7, (1u << 30) - 1);
  reseal(b);
  expect_refused(b, ErrorCode::kFieldOutOfRange, "op 0 (CONV)", "channel 7 multiplier");
  b = good;
  put32(b, shift + 4 * 3, 1);
  reseal(b);
  expect_refused(b, ErrorCode::kFieldOutOfRange, "op 0 (CONV)", "channel 3 shift 1");
  b = good;
  b[op0 + 20] = 3;  // activation
  reseal(b);
  expect_refused(b, ErrorCode::kFieldOutOfRange, "op 0 (CONV)", "activation 3");
  b = good;
  b[op0 + 21] = 1;  // reserved after activation
  reseal(b);
  expect_refused(b, ErrorCode::kNonZeroPadding, "op 0 (CONV)", "reserved");
  b = good;
  put32(b, op0 + 4, 0);  // out_tensor 0: the input cannot be written
  reseal(b);
  expect_refused(b, ErrorCode::kBadGraph, "op 0 (CONV)", "out_tensor 0");
  b = good;
  put32(b, op0, 5);  // in_tensor not yet written
  reseal(b);
  expect_refused(b, ErrorCode::kBadGraph, "op 0 (CONV)", "in_tensor 5 not yet written");
}

TEST(ModelLoader, Sections_TagSizeAndOrderRefused) {
  const Bytes good = golden();
  Bytes b = good;
  const std::size_t s2 = section(good, 2);
  b[s2] = 'X';
  reseal(b);
  expect_refused(b, ErrorCode::kBadSection, "section 2", "unexpected tag");
  b = good;
  put32(b, section(good, 0) + 4, 16 * 12);  // TNSR payload too short for 13 tensors
  reseal(b);
  expect_refused(b, ErrorCode::kBadSection, "section 0", "16 * tensor_count");
  b = good;
  b.insert(b.end(), {0, 0, 0, 0});
  reseal(b);
  expect_refused(b, ErrorCode::kTrailingBytes, "file", "4 bytes after the last section");
}

TEST(ModelLoader, TensorAndEntropyFields_RefusedByName) {
  const Bytes good = golden();
  Bytes b = good;
  put32(b, section(good, 0) + 8 + 16 * 2 + 4, 200);  // tensor 2 zero_point
  reseal(b);
  expect_refused(b, ErrorCode::kFieldOutOfRange, "tensor 2", "zero_point 200");
  b = good;
  const std::size_t entr = section(good, 13) + 8;  // after TNSR and 12 ops
  const std::size_t freq0 = entr + 8;
  b[freq0] = static_cast<std::uint8_t>(b[freq0] + 1);
  reseal(b);
  expect_refused(b, ErrorCode::kFieldOutOfRange, "entropy table 0", "sum");
  b = good;
  b[freq0] = 0;
  b[freq0 + 1] = 0;
  reseal(b);
  expect_refused(b, ErrorCode::kFieldOutOfRange, "entropy table 0", "freq[0] is 0");
  b = good;
  put32(b, entr + 4, 0);  // n_c = 0
  reseal(b);
  expect_refused(b, ErrorCode::kFieldOutOfRange, "entropy table 0", "n_c 0");
}

// Given any truncation (resealed so that only the structure is wrong), the loader refuses it
// without reading out of bounds (ASan) — never accepts a shorter file.
TEST(ModelLoader, EveryTruncation_IsRefused) {
  const Bytes good = golden();
  for (std::size_t len = 0; len < good.size(); len += (len < 4096 ? 4 : 997 * 4)) {
    Bytes b(good.begin(), good.begin() + static_cast<std::ptrdiff_t>(len));
    if (b.size() >= 48) reseal(b);
    const Result<ModelFile> r = load(b);
    EXPECT_FALSE(r.ok()) << "length " << len;
    EXPECT_NE(r.error().code, ErrorCode::kOk);
  }
}

TEST(ModelLoader, File_LoadsTheSameAsBytesAndNamesAnUnreadablePath) {
  const auto from_file = load_model_file(test_support::golden_dir() + "random_model.egm");
  ASSERT_TRUE(from_file) << from_file.error().describe();
  EXPECT_EQ(from_file->model_id, load_model(golden())->model_id);
  const auto missing = load_model_file("/nonexistent/encoder_9.egm");
  EXPECT_FALSE(missing);
  EXPECT_EQ(missing.error().code, ErrorCode::kUnreadable);
  EXPECT_EQ(missing.error().describe(), "/nonexistent/encoder_9.egm: cannot be opened");
}

}  // namespace
}  // namespace edgegrasp::int8::model
