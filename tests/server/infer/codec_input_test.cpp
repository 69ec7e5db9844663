// The model-file tables and the FRAME -> tensor conversions, on the committed golden vectors
// (models/golden: random_model.egm and its latents/bitstreams, written by the Python reference).
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>

#include <fstream>
#include <iterator>

#include "edgegrasp/server/infer/codec_model.hpp"
#include "edgegrasp/server/infer/frame_input.hpp"
#include "edgegrasp/server/infer/image_batch.hpp"
#include "edgegrasp/server/infer/latent_decoder.hpp"

namespace ei = edgegrasp::server::infer;
namespace ep = edgegrasp::protocol;

namespace {

const std::string kGolden = std::string(EDGEGRASP_SOURCE_DIR) + "/models/golden/";

std::vector<std::uint8_t> read_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

ep::Frame latent_frame(const std::string& name, std::uint16_t h, std::uint16_t w,
                       std::uint16_t img_h, std::uint16_t img_w) {
  ep::Frame f;
  f.scheme = ep::Scheme::kLatent;
  f.channels = 64;
  f.height = h;
  f.width = w;
  f.image_height = img_h;
  f.image_width = img_w;
  f.scale = 0.0423f;
  f.data = read_bytes(kGolden + name + ".rans");
  return f;
}

}  // namespace

TEST(CodecModel, Load_GoldenModelIdShapeAndTables) {
  const auto m = ei::load_codec_model(kGolden + "random_model.egm");
  // vectors.json: "c1a35082f47a716e" (digest order) read little-endian.
  EXPECT_EQ(m.model_id, 0x6e717af48250a3c1ULL);
  EXPECT_EQ(m.latent_channels, 64);
  EXPECT_EQ(m.downsample, 8);
  EXPECT_EQ(m.tables.channels(), 64U);
}

TEST(CodecModel, Parse_AnyFlippedByteIsRefused) {
  const auto bytes = read_bytes(kGolden + "random_model.egm");
  // A sample of positions across header, ops and ENTR (all of them takes minutes under ASan).
  for (std::size_t at = 0; at < bytes.size(); at += 997) {
    auto broken = bytes;
    broken[at] ^= 0x10;
    EXPECT_THROW((void)ei::parse_codec_model(broken), std::runtime_error) << "offset " << at;
  }
  auto truncated = bytes;
  truncated.resize(bytes.size() - 4);
  EXPECT_THROW((void)ei::parse_codec_model(truncated), std::runtime_error);
}

// Given the golden bitstreams, the server's entropy decode reproduces the golden int8 latents.
TEST(FrameInput, LatentSymbols_ReproduceGoldenLatentsInNchw) {
  const auto model = ei::load_codec_model(kGolden + "random_model.egm");
  struct Case {
    const char* name;
    std::uint16_t h, w, img_h, img_w;
  };
  for (const Case c : {Case{"tiny_29x37", 4, 5, 29, 37}, Case{"paper_210x150", 27, 19, 210, 150},
                       Case{"qvga_240x320", 30, 40, 240, 320}}) {
    const auto t = ei::latent_symbols(latent_frame(c.name, c.h, c.w, c.img_h, c.img_w), model);
    const auto want = read_bytes(kGolden + c.name + ".latent.i8");  // NHWC
    ASSERT_EQ(t.shape, (std::vector<std::int64_t>{1, 64, c.h, c.w})) << c.name;
    std::size_t mismatches = 0;
    for (std::size_t y = 0; y < c.h; ++y) {
      for (std::size_t x = 0; x < c.w; ++x) {
        for (std::size_t ch = 0; ch < 64; ++ch) {
          const auto expected =
              static_cast<float>(static_cast<std::int8_t>(want[(y * c.w + x) * 64 + ch]));
          mismatches += t.data[(ch * c.h + y) * c.w + x] != expected;
        }
      }
    }
    EXPECT_EQ(mismatches, 0U) << c.name;
  }
}

TEST(FrameInput, LatentSymbols_CorruptStreamIsBadField) {
  const auto model = ei::load_codec_model(kGolden + "random_model.egm");
  auto f = latent_frame("tiny_29x37", 4, 5, 29, 37);
  f.data.resize(f.data.size() - 2);
  try {
    (void)ei::latent_symbols(f, model);
    FAIL() << "truncated stream accepted";
  } catch (const ei::FrameError& e) {
    EXPECT_EQ(e.code(), ep::ErrorCode::kBadField);
  }
  auto g = latent_frame("tiny_29x37", 4, 5, 29, 37);
  g.image_height = 33;  // 4 latent rows * 8 = 32 < 33
  EXPECT_THROW((void)ei::latent_symbols(g, model), ei::FrameError);
}

TEST(FrameInput, RawImage_PlanarFloatOverTwoFiftyFive) {
  ep::Frame f;
  f.scheme = ep::Scheme::kRaw;
  f.channels = 3;
  f.height = f.image_height = 1;
  f.width = f.image_width = 2;
  f.data = {255, 0, 51, 0, 102, 255};
  const auto t = ei::raw_image(f);
  ASSERT_EQ(t.shape, (std::vector<std::int64_t>{1, 3, 1, 2}));
  EXPECT_FLOAT_EQ(t.data[0], 1.0f);  // R of pixel 0
  EXPECT_FLOAT_EQ(t.data[1], 0.0f);  // R of pixel 1
  EXPECT_FLOAT_EQ(t.data[3], 0.4f);  // G of pixel 1
  EXPECT_FLOAT_EQ(t.data[4], 0.2f);  // B of pixel 0
  f.data.pop_back();
  EXPECT_THROW((void)ei::raw_image(f), ei::FrameError);
}

TEST(FrameInput, JpegImage_DecodesToRgbAndChecksSize) {
  cv::Mat bgr(8, 16, CV_8UC3, cv::Scalar(255, 0, 0));  // pure blue in OpenCV's BGR
  std::vector<std::uint8_t> jpeg;
  ASSERT_TRUE(cv::imencode(".jpg", bgr, jpeg, {cv::IMWRITE_JPEG_QUALITY, 100}));
  ep::Frame f;
  f.scheme = ep::Scheme::kJpeg;
  f.channels = 3;
  f.height = f.image_height = 8;
  f.width = f.image_width = 16;
  f.data = jpeg;
  const auto t = ei::jpeg_image(f);
  ASSERT_EQ(t.shape, (std::vector<std::int64_t>{1, 3, 8, 16}));
  EXPECT_LT(t.data[0], 0.05f);           // R plane
  EXPECT_GT(t.data[2 * 8 * 16], 0.95f);  // B plane
  f.image_width = 15;
  EXPECT_THROW((void)ei::jpeg_image(f), ei::FrameError);
  f.image_width = 16;
  f.data = {0xFF, 0xD8, 0x00, 0x01};
  EXPECT_THROW((void)ei::jpeg_image(f), ei::FrameError);
}

// Given views of a [2, 3, 4, 5] batch, a crop is gathered with one copy, and views that are the
// whole batch in order are the batch itself.
TEST(ImageBatch, CropIsGatheredAndAWholeTensorPassesThrough) {
  ei::Tensor batch({2, 3, 4, 5});
  for (std::size_t i = 0; i < batch.size(); ++i) batch.data[i] = static_cast<float>(i);
  const ei::ImageView crop[] = {{&batch, 1, 2, 3}, {&batch, 1, 2, 3}};
  const ei::ImageBatch cropped(crop);
  ASSERT_TRUE(cropped.copied());
  const auto& c = cropped.tensor();
  ASSERT_EQ(c.shape, (std::vector<std::int64_t>{2, 3, 2, 3}));
  EXPECT_EQ(c.data[0], 60.0f);   // image 1, channel 0, (0, 0)
  EXPECT_EQ(c.data[3], 65.0f);   // (1, 0)
  EXPECT_EQ(c.data[6], 80.0f);   // channel 1
  EXPECT_EQ(c.data[18], 60.0f);  // the second view
  const ei::ImageView whole[] = {{&batch, 0, 4, 5}, {&batch, 1, 4, 5}};
  const ei::ImageBatch passed(whole);
  EXPECT_FALSE(passed.copied());
  EXPECT_EQ(&passed.tensor(), &batch);
  const ei::ImageView swapped[] = {{&batch, 1, 4, 5}, {&batch, 0, 4, 5}};
  const ei::ImageBatch reordered(swapped);
  ASSERT_TRUE(reordered.copied());
  EXPECT_EQ(reordered.tensor().data[0], 60.0f);
}

// Regression (attack run on a275e76): a ~5.8 KB FRAME declaring a 64 x 8192 x 8192 latent for a
// 240 x 320 image made the server allocate channels x height x width bytes, and the bad_alloc
// ended the process. Given such shapes, then the frame is refused as bad_field before anything
// is allocated, whatever the bitstream holds.
TEST(FrameInput, LatentSymbols_ShapeOtherThanTheModelsIsRefusedBeforeAllocating) {
  const auto model = ei::load_codec_model(kGolden + "random_model.egm");
  auto huge = latent_frame("tiny_29x37", 4, 5, 29, 37);
  huge.image_height = 240;
  huge.image_width = 320;
  huge.height = 8192;
  huge.width = 8192;
  try {
    (void)ei::latent_symbols(huge, model);
    FAIL() << "a 8192 x 8192 latent for a 240 x 320 image was accepted";
  } catch (const ei::FrameError& e) {
    EXPECT_EQ(e.code(), ep::ErrorCode::kBadField);
    EXPECT_NE(std::string(e.what()).find("30x40"), std::string::npos) << e.what();
  }
  // One row too many or too few is refused the same way: the shape is exact.
  auto taller = latent_frame("tiny_29x37", 4, 5, 29, 37);
  taller.height = 5;
  EXPECT_THROW((void)ei::latent_symbols(taller, model), ei::FrameError);
  // An image above the server's size limit is refused whatever its latent.
  auto big_image = latent_frame("tiny_29x37", 4, 5, 29, 37);
  big_image.image_height = 8192;
  big_image.image_width = 8192;
  big_image.height = big_image.width = 1024;
  EXPECT_THROW((void)ei::latent_symbols(big_image, model), ei::FrameError);
}

// Regression: a JPEG is decoded only when its header declares the FRAME's size, so a small file
// declaring a huge image (a decompression bomb) is never decoded.
TEST(FrameInput, JpegImage_DeclaredSizeCheckedBeforeDecoding) {
  cv::Mat bgr(8, 16, CV_8UC3, cv::Scalar(0, 255, 0));
  std::vector<std::uint8_t> jpeg;
  ASSERT_TRUE(cv::imencode(".jpg", bgr, jpeg, {cv::IMWRITE_JPEG_QUALITY, 90}));
  // Rewrite the SOF0 dimensions to 60000 x 60000 (the scan data stays that of 16 x 8).
  // Walk the marker segments (FF xx, 2-byte big-endian length) to the frame header.
  bool patched = false;
  for (std::size_t i = 2; i + 8 < jpeg.size() && jpeg[i] == 0xFF;) {
    const std::uint8_t marker = jpeg[i + 1];
    if (marker == 0xC0 || marker == 0xC1 || marker == 0xC2) {
      jpeg[i + 5] = 0xEA;  // height 0xEA60 = 60000
      jpeg[i + 6] = 0x60;
      jpeg[i + 7] = 0xEA;  // width
      jpeg[i + 8] = 0x60;
      patched = true;
      break;
    }
    i += 2 + ((std::size_t{jpeg[i + 2]} << 8) | jpeg[i + 3]);
  }
  ASSERT_TRUE(patched);
  ep::Frame f;
  f.scheme = ep::Scheme::kJpeg;
  f.channels = 3;
  f.height = f.image_height = 8;
  f.width = f.image_width = 16;
  f.data = jpeg;
  try {
    (void)ei::jpeg_image(f);
    FAIL() << "a JPEG declaring 60000 x 60000 for a 16 x 8 FRAME was decoded";
  } catch (const ei::FrameError& e) {
    EXPECT_EQ(e.code(), ep::ErrorCode::kBadField);
    EXPECT_NE(std::string(e.what()).find("60000x60000"), std::string::npos) << e.what();
  }
  // And a FRAME claiming that size itself is over the server's limit.
  f.height = f.image_height = 8000;
  f.width = f.image_width = 8000;
  EXPECT_THROW((void)ei::jpeg_image(f), ei::FrameError);
}
