// DEPTH_TO_SPACE (models/FORMAT.md sections 1 and 4, format version 2): the reference kernel's
// channel order, the loader's D2S section and int8-input header, and the graph runner's op.
#include <gtest/gtest.h>

#include <cstring>
#include <numeric>
#include <vector>

#include "edgegrasp/int8/kernels/reference/depth_to_space.hpp"
#include "edgegrasp/int8/model/graph_runner.hpp"
#include "edgegrasp/int8/model/model_loader.hpp"
#include "edgegrasp/protocol/crc32c.hpp"

#if EDGEGRASP_TEST_HAVE_OPENSSL
#include <openssl/sha.h>
#endif

namespace edgegrasp::int8 {
namespace {

using Bytes = std::vector<std::uint8_t>;

// Given a 1×1 pixel of channels 10, 11, 12, 13 and block 2, the output is the 2×2 block
// [[10, 11], [12, 13]] (pixel_shuffle: channel (c·b + dy)·b + dx goes to (dy, dx)).
TEST(ReferenceDepthToSpace, OnePixel_ChannelsFillTheBlockRowByRow) {
  const kernels::DepthToSpaceParams p{1, 1, 1, 2};
  ASSERT_TRUE(kernels::depth_to_space_is_valid(p));
  const std::vector<std::int8_t> in{10, 11, 12, 13};
  std::vector<std::int8_t> out(4);
  kernels::reference::depth_to_space(p, in, out);
  EXPECT_EQ(out, (std::vector<std::int8_t>{10, 11, 12, 13}));
}

// Given 2×3 pixels of 2·3² channels and block 3, every output value is the input value the
// formula names, and every input value is used exactly once.
TEST(ReferenceDepthToSpace, Block3_EveryValueLandsWhereTheFormulaSays) {
  const kernels::DepthToSpaceParams p{2, 3, 2, 3};
  const std::size_t n = kernels::depth_to_space_elements(p);
  ASSERT_EQ(n, 2u * 3u * 18u);
  std::vector<std::int8_t> in(n);
  for (std::size_t i = 0; i < n; ++i) in[i] = static_cast<std::int8_t>(i - 54);  // all distinct
  std::vector<std::int8_t> out(n);
  kernels::reference::depth_to_space(p, in, out);
  for (int y = 0; y < 6; ++y) {
    for (int x = 0; x < 9; ++x) {
      for (int c = 0; c < 2; ++c) {
        const int src = ((y / 3) * 3 + x / 3) * 18 + (c * 3 + y % 3) * 3 + x % 3;
        ASSERT_EQ(out[static_cast<std::size_t>((y * 9 + x) * 2 + c)],
                  in[static_cast<std::size_t>(src)])
            << y << "," << x << "," << c;
      }
    }
  }
}

TEST(ReferenceDepthToSpace, Validity_BlockAndSizes) {
  EXPECT_FALSE(kernels::depth_to_space_is_valid({1, 1, 1, 1}));
  EXPECT_FALSE(kernels::depth_to_space_is_valid({1, 1, 1, 9}));
  EXPECT_FALSE(kernels::depth_to_space_is_valid({0, 1, 1, 2}));
  EXPECT_TRUE(kernels::depth_to_space_is_valid({4, 4, 1024, 8}));
}

// A version 2 file built field by field as FORMAT.md section 4 lays it out: an int8 input of
// 8 channels (zero point 5), D2S block 2 to 2 channels, a 1×1 conv (w = identity, m = 1/2) to the
// latent (zero point 0), two placeholder tables.
struct TinyV2 {
  std::uint32_t version = 2;
  std::uint16_t input_kind = 1;
  std::uint8_t pad_rule = 1;
  std::uint8_t block = 2;
  std::uint32_t d2s_out_channels = 2;
  std::int32_t d2s_out_zp = 5;
  std::uint32_t d2s_payload = 12;
  std::uint8_t d2s_reserved = 0;

  Bytes bytes() const {
    Bytes b;
    const auto u8 = [&](std::uint32_t v) { b.push_back(static_cast<std::uint8_t>(v)); };
    const auto u16 = [&](std::uint32_t v) { u8(v & 0xFF), u8(v >> 8); };
    const auto u32 = [&](std::uint32_t v) { u16(v & 0xFFFF), u16(v >> 16); };
    const auto f32 = [&](float f) {
      std::uint32_t v;
      std::memcpy(&v, &f, 4);
      u32(v);
    };
    const auto tag = [&](const char* t, std::uint32_t size) {
      for (int i = 0; i < 4; ++i) u8(static_cast<std::uint8_t>(t[i]));
      u32(size);
    };
    for (const char c : std::string("EGMODEL")) u8(static_cast<std::uint8_t>(c));
    u8(0);
    u32(version), u32(48), u32(0), u32(0);  // total_size and crc32c sealed below
    for (int i = 0; i < 8; ++i) u8(0);      // model_id, sealed below
    u16(4), u16(4), u16(8), u16(1), u8(pad_rule), u8(2), u16(3), u16(2), u16(input_kind);
    tag("TNSR", 48);
    u32(8), u32(5), f32(1.0f), u32(0);
    u32(d2s_out_channels), u32(static_cast<std::uint32_t>(d2s_out_zp)), f32(1.0f), u32(0);
    u32(2), u32(0), f32(0.25f), u32(0);
    tag("D2S ", d2s_payload);
    u32(0), u32(1), u8(block), u8(d2s_reserved), u8(0), u8(0);
    for (std::uint32_t i = 12; i < d2s_payload; ++i) u8(0);
    tag("CONV", 40 + 4 + 4 * 2 * 3);
    u32(1), u32(2), u8(1), u8(1), u8(1), u8(1), u32(0), u16(2), u16(2), u8(0), u8(0), u8(0), u8(0);
    u32(static_cast<std::uint32_t>(-128)), u32(127), f32(0.0f), u32(0);
    u8(1), u8(0), u8(0), u8(1);    // OHWI identity
    u32(0), u32(0);                // bias
    u32(1u << 30), u32(1u << 30);  // multiplier: 2^30 · 2^(0 − 31) = 1/2
    u32(0), u32(0);                // shift
    tag("ENTR", 2 * 12);
    for (int c = 0; c < 2; ++c) u32(0), u32(1), u16(32768), u16(32768);
    seal(b);
    return b;
  }

  static void seal(Bytes& b) {
    const auto put32 = [&](std::size_t off, std::uint32_t v) {
      for (int i = 0; i < 4; ++i)
        b[off + static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(v >> (8 * i));
    };
    put32(16, static_cast<std::uint32_t>(b.size()));
#if EDGEGRASP_TEST_HAVE_OPENSSL
    std::uint8_t digest[SHA256_DIGEST_LENGTH];
    SHA256(b.data() + 32, b.size() - 32, digest);
    std::memcpy(b.data() + 24, digest, 8);
#endif
    put32(20, protocol::crc32c(std::span(b).subspan(24)));
  }
};

void expect_refused(const Bytes& b, ErrorCode e, const std::string& where,
                    const std::string& what) {
  const auto r = model::load_model(b);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, e) << r.error().describe();
  EXPECT_NE(r.error().where.find(where), std::string::npos) << r.error().describe();
  EXPECT_NE(r.error().message.find(what), std::string::npos) << r.error().describe();
}

TEST(ModelLoaderV2, TinyFile_LoadsItsInputKindAndD2S) {
  const auto r = model::load_model(TinyV2{}.bytes());
  ASSERT_TRUE(r) << r.error().describe();
  EXPECT_EQ(r->format_version, 2u);
  EXPECT_EQ(r->input_kind, model::InputKind::kInt8Tensor);
  EXPECT_EQ(r->in_channels, 8);
  ASSERT_EQ(r->ops.size(), 2u);
  const auto& d2s = std::get<model::DepthToSpaceOp>(r->ops[0]);
  EXPECT_EQ(d2s.params.block, 2);
  EXPECT_EQ(d2s.params.out_ch, 2);
  EXPECT_EQ(d2s.out_tensor, 1u);
}

// Given a well-formed version 2 file, each broken D2S or header rule (resealed, so the rule and
// not the CRC refuses it) is refused naming the op and the field.
TEST(ModelLoaderV2, CorruptD2S_EachRuleRefusedByName) {
  TinyV2 t;
  t.block = 1;
  expect_refused(t.bytes(), ErrorCode::kFieldOutOfRange, "op 0 (D2S)", "block 1 outside [2, 8]");
  t = {};
  t.block = 9;
  expect_refused(t.bytes(), ErrorCode::kFieldOutOfRange, "op 0 (D2S)", "block 9");
  t = {};
  t.block = 3;  // 8 channels, block² = 9
  expect_refused(t.bytes(), ErrorCode::kFieldOutOfRange, "op 0 (D2S)",
                 "in channels 8 not a multiple of block² = 9");
  t = {};
  t.d2s_out_channels = 4;  // 8 / 4 = 2 ≠ 4 (the conv's in_ch is 2, but D2S refuses first)
  expect_refused(t.bytes(), ErrorCode::kFieldOutOfRange, "op 0 (D2S)",
                 "out channels 4 != in channels / block² = 2");
  t = {};
  t.d2s_out_zp = 6;
  expect_refused(t.bytes(), ErrorCode::kFieldOutOfRange, "op 0 (D2S)", "zero point");
  t = {};
  t.d2s_payload = 16;
  expect_refused(t.bytes(), ErrorCode::kBadSection, "op 0 (D2S)", "payload_size 16 != 12");
  t = {};
  t.d2s_reserved = 1;
  expect_refused(t.bytes(), ErrorCode::kNonZeroPadding, "op 0 (D2S)", "reserved");
  t = {};
  t.version = 1;  // version 1 has neither input_kind nor D2S
  expect_refused(t.bytes(), ErrorCode::kNonZeroPadding, "header", "reserved field not 0");
  t = {};
  t.pad_rule = 0;
  expect_refused(t.bytes(), ErrorCode::kFieldOutOfRange, "header", "needs pad_rule 1");
  t = {};
  t.input_kind = 2;
  expect_refused(t.bytes(), ErrorCode::kFieldOutOfRange, "header", "input_kind 2 outside [0, 1]");
  t = {};
  t.version = 3;
  expect_refused(t.bytes(), ErrorCode::kBadVersion, "header", "format_version 3 unsupported");
}

TEST(ModelLoaderV2, EveryTruncation_IsRefused) {
  const Bytes good = TinyV2{}.bytes();
  for (std::size_t n = 0; n < good.size(); n += 4) {
    Bytes cut(good.begin(), good.begin() + static_cast<std::ptrdiff_t>(n));
    if (n >= 48) TinyV2::seal(cut);
    EXPECT_FALSE(model::load_model(cut).ok()) << n;
  }
}

// Given the tiny model at a 2×3 input, run_tensor() puts channels (c·2 + dy)·2 + dx of each pixel
// at (dy, dx) and the conv halves (x − 5) with rounding; run() refuses the int8-input model.
TEST(GraphRunnerV2, D2SThenConv_MatchesTheFormulaOnEveryThreadCount) {
  const auto m = model::load_model(TinyV2{}.bytes());
  ASSERT_TRUE(m) << m.error().describe();
  std::vector<std::int8_t> in(2 * 3 * 8);
  std::iota(in.begin(), in.end(), std::int8_t{-40});
  for (const std::uint32_t threads : {1u, 2u, 3u}) {
    model::RunnerOptions opt;
    opt.threads = threads;
    opt.min_split_work = 0;
    opt.measured_fallback = false;
    opt.plan = model::ArenaPlan::kKeepAll;
    auto r = model::GraphRunner::create(*m, 2, 3, kernels::best_isa(), opt);
    ASSERT_TRUE(r) << r.error().describe();
    EXPECT_EQ(r->latent_shape().h, 4);
    EXPECT_EQ(r->latent_shape().w, 6);
    const auto out = r->run_tensor(in);
    ASSERT_TRUE(out) << out.error().describe();
    for (int y = 0; y < 4; ++y) {
      for (int x = 0; x < 6; ++x) {
        for (int c = 0; c < 2; ++c) {
          const int v =
              in[static_cast<std::size_t>(((y / 2) * 3 + x / 2) * 8 + (c * 2 + y % 2) * 2 + x % 2)];
          // requantize(d, 2^30, 0) = SRDHM(d, 2^30): d / 2 with halves rounded up (section 1's
          // nudge, then truncation toward zero), i.e. floor((d + 1) / 2).
          const int d = v - 5;
          const int want = d >= -1 ? (d + 1) / 2 : -((-d) / 2);
          ASSERT_EQ((*out)[static_cast<std::size_t>((y * 6 + x) * 2 + c)], want) << y << x << c;
        }
      }
    }
    const std::vector<std::uint8_t> rgb(2 * 3 * 3);
    const auto refused = r->run(rgb);
    ASSERT_FALSE(refused);
    EXPECT_EQ(refused.error().code, ErrorCode::kInvalidArgument);
    const auto short_input = r->run_tensor(std::span(in).first(47));
    ASSERT_FALSE(short_input);
    EXPECT_EQ(short_input.error().describe(), "input: tensor of 47 values, expected 2x3x8");
  }
}

}  // namespace
}  // namespace edgegrasp::int8
