// Codec v2 on the server: the bundle (.egc) as a CodecModel and the v2 LATENT data decoded by the
// integer hyper path, on the golden vectors of tests/data/codec_v2 (training/codec/golden_v2.py:
// y of models/golden/random_model.egm, ẑ and y coded by the Python reference). The bundle is
// those golden parts assembled as models/FORMAT.md §5 lays them out (test_support's
// assemble_codec_bundle, byte for byte training/codec/bundle.py's layout).
#include <gtest/gtest.h>

#include <atomic>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <thread>

#include "edgegrasp/server/infer/codec_model.hpp"
#include "edgegrasp/server/infer/latent_decoder.hpp"
#include "edgegrasp/server/infer/latent_decoder_v2.hpp"
#include "edgegrasp/test_support/codec_bundle_bytes.hpp"

namespace ei = edgegrasp::server::infer;
namespace ep = edgegrasp::protocol;
namespace ts = edgegrasp::test_support;

namespace {

const std::string kSrc = EDGEGRASP_SOURCE_DIR;
const std::string kV2 = kSrc + "/tests/data/codec_v2/";

std::vector<std::uint8_t> read_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read " + path);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

std::vector<std::uint8_t> golden_bundle() {
  return ts::assemble_codec_bundle(read_bytes(kSrc + "/models/golden/random_model.egm"),
                                   read_bytes(kV2 + "hyper_encoder.egm"),
                                   read_bytes(kV2 + "hyper_decoder.egm"),
                                   read_bytes(kSrc + "/tests/data/entropy/indexed/tables.bin"));
}

// vectors.json's three vectors: the image, y's h x w (C = 64, f = 8).
struct Vector {
  const char* name;
  std::uint16_t img_h, img_w, h, w;
};
constexpr Vector kVectors[] = {
    {"a_64x64", 64, 64, 8, 8}, {"b_96x128", 96, 128, 12, 16}, {"c_40x56", 40, 56, 5, 7}};

// The v2 stream as FORMAT.md §5 lays it out, written here from the spec (not by the code under
// test): stream_version 2, three zero bytes, u32 z_bytes little-endian, ẑ's stream, y's stream.
std::vector<std::uint8_t> v2_data(std::span<const std::uint8_t> z,
                                  std::span<const std::uint8_t> y) {
  const auto n = static_cast<std::uint32_t>(z.size());
  std::vector<std::uint8_t> d = {2,
                                 0,
                                 0,
                                 0,
                                 static_cast<std::uint8_t>(n),
                                 static_cast<std::uint8_t>(n >> 8),
                                 static_cast<std::uint8_t>(n >> 16),
                                 static_cast<std::uint8_t>(n >> 24)};
  d.insert(d.end(), z.begin(), z.end());
  d.insert(d.end(), y.begin(), y.end());
  return d;
}

ep::Frame v2_frame(const Vector& v, float scale) {
  ep::Frame f;
  f.scheme = ep::Scheme::kLatent;
  f.channels = 64;
  f.height = v.h;
  f.width = v.w;
  f.image_height = v.img_h;
  f.image_width = v.img_w;
  f.scale = scale;
  f.data = v2_data(read_bytes(kV2 + v.name + ".z.rans"), read_bytes(kV2 + v.name + ".y.rans"));
  return f;
}

// Mismatches between a decoded NCHW tensor and the golden y (NHWC int8).
std::size_t mismatches(const ei::Tensor& t, const Vector& v) {
  const auto want = read_bytes(kV2 + v.name + ".y.i8");
  if (want.size() != std::size_t{64} * v.h * v.w || t.data.size() != want.size()) return ~0u;
  std::size_t bad = 0;
  for (std::size_t y = 0; y < v.h; ++y) {
    for (std::size_t x = 0; x < v.w; ++x) {
      for (std::size_t ch = 0; ch < 64; ++ch) {
        const auto expected =
            static_cast<float>(static_cast<std::int8_t>(want[(y * v.w + x) * 64 + ch]));
        bad += t.data[(ch * v.h + y) * v.w + x] != expected;
      }
    }
  }
  return bad;
}

void expect_bad_field(const ep::Frame& f, const ei::CodecModel& m, const std::string& says,
                      const std::string& what) {
  try {
    (void)ei::latent_symbols(f, m);
    ADD_FAILURE() << what << ": accepted";
  } catch (const ei::FrameError& e) {
    EXPECT_EQ(e.code(), ep::ErrorCode::kBadField) << what << ": " << e.what();
    EXPECT_NE(std::string(e.what()).find(says), std::string::npos)
        << what << ": the reason does not say '" << says << "': " << e.what();
  }
}

}  // namespace

// Given the golden parts as a bundle, the server reads it as a v2 codec: the bundle's own id (not
// the encoder's), the encoder's C, f and Δ.
TEST(CodecModelV2, Bundle_IsAV2CodecWithTheBundlesIdAndTheEncodersShape) {
  const auto bytes = golden_bundle();
  const auto m = ei::parse_codec_model(bytes);
  EXPECT_EQ(m.version, ei::CodecVersion::kV2);
  std::uint64_t id = 0;
  for (std::size_t i = 0; i < 8; ++i) id |= std::uint64_t{bytes[24 + i]} << (8 * i);
  EXPECT_EQ(m.model_id, id);
  EXPECT_NE(m.model_id, 0x6e717af48250a3c1ULL);  // random_model.egm's own id
  EXPECT_EQ(m.latent_channels, 64);
  EXPECT_EQ(m.downsample, 8);
  EXPECT_GT(m.latent_step, 0.0f);
  ASSERT_NE(m.hyper, nullptr);
  // And from a file, whatever its name says: the magic decides.
  const auto path = std::filesystem::temp_directory_path() / "server_codec_v2_test.egc";
  std::ofstream(path, std::ios::binary)
      .write(reinterpret_cast<const char*>(bytes.data()),
             static_cast<std::streamsize>(bytes.size()));
  EXPECT_EQ(ei::load_codec_model(path.string()).model_id, id);
  std::filesystem::remove(path);
}

// Given a bundle broken in a way FORMAT.md §5 refuses, loading it fails with the parser's own
// reason, naming the part.
TEST(CodecModelV2, Bundle_CorruptIsRefusedWithTheParsersReason) {
  const auto good = golden_bundle();
  const auto refused = [](const std::vector<std::uint8_t>& b, const std::string& says) {
    try {
      (void)ei::parse_codec_model(b);
      ADD_FAILURE() << "accepted; wanted a refusal saying '" << says << "'";
    } catch (const std::runtime_error& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find("codec bundle: "), std::string::npos) << what;
      EXPECT_NE(what.find(says), std::string::npos) << what;
    }
  };
  auto flipped = good;
  flipped[good.size() / 2] ^= 0x40;  // inside an embedded file: the bundle's CRC catches it
  refused(flipped, "crc");
  auto truncated = good;
  truncated.resize(good.size() - 4);
  refused(truncated, "bundle header");
  auto levels = good;  // scale_levels 63, resealed so the rule itself refuses it
  ts::put_le32(levels, 44, 63);
  ts::reseal_codec_bundle(levels);
  refused(levels, "bundle header");
  auto version = good;
  ts::put_le32(version, 8, 2);
  ts::reseal_codec_bundle(version);
  refused(version, "bundle_version");
  // And a v1 model file is still read as one.
  EXPECT_EQ(ei::load_codec_model(kSrc + "/models/golden/random_model.egm").version,
            ei::CodecVersion::kV1);
}

// Given the golden ẑ and y streams in the v2 layout, the server decodes exactly the golden y
// (bit for bit the Python reference's and the edge's), for latents that need h_s's crop (5x7)
// and that do not.
TEST(LatentDecoderV2, GoldenStreams_DecodeToTheGoldenY) {
  const auto m = ei::parse_codec_model(golden_bundle());
  for (const auto& v : kVectors) {
    const auto t = ei::latent_symbols(v2_frame(v, m.latent_step), m);
    ASSERT_EQ(t.shape, (std::vector<std::int64_t>{1, 64, v.h, v.w})) << v.name;
    EXPECT_EQ(mismatches(t, v), 0U) << v.name;
  }
}

// Given the Python pipeline's whole FRAME data (tests/data/codec_v2: bundle.egc and
// <name>.frame.bin, training/codec/pipeline_v2.encode), the server holds the bundle under
// vectors.json's id and decodes every frame to the golden y.
TEST(LatentDecoderV2, PythonWholePathFrames_DecodeToTheGoldenY) {
  const auto m = ei::load_codec_model(kV2 + "bundle.egc");
  ASSERT_EQ(m.version, ei::CodecVersion::kV2);
  EXPECT_EQ(m.model_id, 0xf215a9eb132a5c61ULL);  // vectors.json "615c2a13eba915f2", read LE
  for (const auto& v : kVectors) {
    auto f = v2_frame(v, m.latent_step);
    f.data = read_bytes(kV2 + v.name + ".frame.bin");
    EXPECT_EQ(mismatches(ei::latent_symbols(f, m), v), 0U) << v.name;
  }
}

// Given v2 data broken in each way the v2 layout refuses, the frame is refused as bad_field with
// a reason naming what is wrong.
TEST(LatentDecoderV2, CorruptData_IsBadFieldNamingTheField) {
  const auto m = ei::parse_codec_model(golden_bundle());
  const Vector& v = kVectors[0];
  const auto good = v2_frame(v, m.latent_step);
  const std::size_t z_bytes = read_bytes(kV2 + std::string(v.name) + ".z.rans").size();

  auto version = good;
  version.data[0] = 1;
  expect_bad_field(version, m, "stream_version", "stream_version 1");
  auto reserved = good;
  reserved.data[2] = 7;
  expect_bad_field(reserved, m, "reserved", "reserved byte");
  auto odd = good;
  odd.data[4] = static_cast<std::uint8_t>(z_bytes + 1);
  expect_bad_field(odd, m, "z_bytes", "odd z_bytes");
  auto long_z = good;
  ts::put_le32(long_z.data, 4, static_cast<std::uint32_t>(long_z.data.size()));
  expect_bad_field(long_z, m, "z_bytes", "z_bytes past the data");
  auto short_data = good;
  short_data.data.resize(10);
  expect_bad_field(short_data, m, "latent stream", "10 bytes");
  auto z_broken = good;
  z_broken.data[8 + z_bytes / 2] ^= 0x5A;
  expect_bad_field(z_broken, m, "stream", "a flipped ẑ byte");
  auto y_truncated = good;
  y_truncated.data.resize(good.data.size() - 2);
  expect_bad_field(y_truncated, m, "y stream", "y two bytes short");
  auto y_broken = good;
  y_broken.data[good.data.size() - 3] ^= 0x21;
  expect_bad_field(y_broken, m, "stream", "a flipped y byte");
  // A v1 bitstream sent under a v2 model's id is refused, not decoded as something.
  auto v1 = good;
  v1.data = read_bytes(kSrc + "/models/golden/qvga_240x320.rans");
  v1.image_height = 240;
  v1.image_width = 320;
  v1.height = 30;
  v1.width = 40;
  EXPECT_THROW((void)ei::latent_symbols(v1, m), ei::FrameError);
}

// Given one pool shared by four threads decoding frames of two latent sizes, every decode is the
// golden y (no decoder is used by two threads at once) and the pool keeps the idle decoders, at
// most kMaxIdle of them whatever the sizes asked for.
TEST(LatentDecoderV2, Pool_ThreadsShareItAndIdleDecodersAreBounded) {
  const auto m = ei::parse_codec_model(golden_bundle());
  const ei::LatentDecoderV2Pool pool(m);
  EXPECT_EQ(pool.idle(), 0U);
  const ep::Frame frames[] = {v2_frame(kVectors[0], m.latent_step),
                              v2_frame(kVectors[2], m.latent_step)};
  std::atomic<std::size_t> bad{0};
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t) {
    threads.emplace_back([&, t] {
      for (int i = 0; i < 12; ++i) {
        const int which = (t + i) % 2;
        const auto& f = frames[which];
        ei::Tensor out({1, 64, f.height, f.width});
        pool.decode(f, out.data);
        bad += mismatches(out, kVectors[which == 0 ? 0 : 2]);
      }
    });
  }
  for (auto& t : threads) t.join();
  EXPECT_EQ(bad.load(), 0U);
  // Both sizes kept; at most one decoder per thread and size was ever made (4 x 2).
  EXPECT_GE(pool.idle(), 2U);
  EXPECT_LE(pool.idle(), 8U);
  // Many sizes: the idle decoders stay bounded (the least recently used go).
  for (int h = 4; h < 16; ++h) pool.prepare(h, 8);
  EXPECT_EQ(pool.idle(), ei::LatentDecoderV2Pool::kMaxIdle);
  // And a decoder made by prepare() decodes: the golden frame of that size still matches.
  ei::Tensor out({1, 64, frames[0].height, frames[0].width});
  pool.decode(frames[0], out.data);
  EXPECT_EQ(mismatches(out, kVectors[0]), 0U);
}
