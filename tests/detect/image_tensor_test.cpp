// detect's one image conversion (image_tensor.hpp): interleaved 8-bit pixels -> planar R, G, B
// floats x · (1/255), from RGB or BGR, packed or with a row stride.
#include "edgegrasp/detect/image_tensor.hpp"

#include <gtest/gtest.h>

#include <cstdint>
#include <vector>

namespace edgegrasp::detect {
namespace {

float unit(int x) {
  return static_cast<float>(x) * (1.0F / 255.0F);
}

TEST(ImageTensor, PackedRgb_GoesToPlanesInRgbOrder) {
  // 1 row, 2 pixels: (0, 1, 2) and (253, 254, 255).
  const std::vector<std::uint8_t> rgb{0, 1, 2, 253, 254, 255};
  const Tensor t = image_tensor(rgb, 1, 2);
  EXPECT_EQ(t.shape, (std::vector<std::int64_t>{1, 3, 1, 2}));
  EXPECT_EQ(t.data, (std::vector<float>{unit(0), unit(253), unit(1), unit(254), unit(2), 1.0F}));
}

TEST(ImageTensor, BgrRowsWithStride_SkipThePaddingAndSwapRAndB) {
  // 2 rows of 1 pixel, each row padded to 5 bytes; BGR (10, 20, 30) then (40, 50, 60).
  const std::vector<std::uint8_t> bgr{10, 20, 30, 99, 99, 40, 50, 60, 99, 99};
  std::vector<float> out(6, -1.0F);
  to_planar_unit(bgr.data(), 2, 1, 5, ChannelOrder::kBgr, out.data());
  EXPECT_EQ(out, (std::vector<float>{unit(30), unit(60), unit(20), unit(50), unit(10), unit(40)}));
}

TEST(ImageTensor, EveryValue_IsTheProductWithTheReciprocal) {
  std::vector<std::uint8_t> rgb(256 * 3);
  for (int x = 0; x < 256; ++x) {
    for (int c = 0; c < 3; ++c)
      rgb[static_cast<std::size_t>(3 * x + c)] = static_cast<std::uint8_t>(x);
  }
  const Tensor t = image_tensor(rgb, 16, 16);
  for (int x = 0; x < 256; ++x) {
    for (int c = 0; c < 3; ++c) {
      EXPECT_EQ(t.data[static_cast<std::size_t>(c * 256 + x)], unit(x)) << x << " " << c;
    }
  }
}

}  // namespace
}  // namespace edgegrasp::detect
