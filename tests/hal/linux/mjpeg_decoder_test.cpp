#include "edgegrasp/hal/linux/mjpeg_decoder.hpp"

#include <gtest/gtest.h>

#include <cstdlib>
#include <vector>

#ifdef EDGEGRASP_HAL_HAVE_MJPEG
#include <turbojpeg.h>
#endif

namespace edgegrasp::hal::linuxhal {
namespace {

#ifdef EDGEGRASP_HAL_HAVE_MJPEG

std::vector<uint8_t> compress(const std::vector<uint8_t>& rgb, int w, int h) {
  tjhandle tj = tjInitCompress();
  unsigned char* out = nullptr;
  unsigned long size = 0;
  EXPECT_EQ(tjCompress2(tj, rgb.data(), w, 0, h, TJPF_RGB, &out, &size, TJSAMP_422, 95, 0), 0);
  std::vector<uint8_t> jpeg(out, out + size);
  tjFree(out);
  tjDestroy(tj);
  return jpeg;
}

TEST(MjpegDecoder, Decode_RoundTripsWithinJpegError) {
  const int w = 32;
  const int h = 16;
  std::vector<uint8_t> rgb(static_cast<std::size_t>(w * h * 3));
  for (std::size_t i = 0; i < rgb.size(); ++i) rgb[i] = static_cast<uint8_t>((i / 3 % 32) * 8);
  const auto jpeg = compress(rgb, w, h);
  MjpegDecoder dec;
  std::vector<uint8_t> out(rgb.size());
  std::string err;
  ASSERT_TRUE(dec.decode(jpeg, w, h, out, err)) << err;
  int worst = 0;
  for (std::size_t i = 0; i < rgb.size(); ++i) worst = std::max(worst, std::abs(rgb[i] - out[i]));
  EXPECT_LE(worst, 24);
}

TEST(MjpegDecoder, Decode_RejectsSizeMismatchAndGarbage) {
  const std::vector<uint8_t> rgb(16 * 8 * 3, 128);
  const auto jpeg = compress(rgb, 16, 8);
  MjpegDecoder dec;
  std::vector<uint8_t> out(32 * 8 * 3);
  std::string err;
  EXPECT_FALSE(dec.decode(jpeg, 32, 8, out, err));
  EXPECT_NE(err.find("16x8"), std::string::npos) << err;
  const std::vector<uint8_t> garbage(100, 0x55);
  EXPECT_FALSE(dec.decode(garbage, 16, 8, out, err));
  EXPECT_FALSE(dec.decode({}, 16, 8, out, err));
}

#else

TEST(MjpegDecoder, Unavailable_SaysSo) {
  MjpegDecoder dec;
  std::vector<uint8_t> out(12);
  std::string err;
  EXPECT_FALSE(MjpegDecoder::available());
  EXPECT_FALSE(dec.decode({}, 2, 2, out, err));
  EXPECT_NE(err.find("libturbojpeg"), std::string::npos);
}

#endif

}  // namespace
}  // namespace edgegrasp::hal::linuxhal
