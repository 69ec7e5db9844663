#include "rgb_tensor.hpp"

#include <stdexcept>

namespace edgegrasp::detect::tools {

std::vector<float> bgr_to_nchw_rgb(const cv::Mat& bgr) {
  if (bgr.type() != CV_8UC3) throw std::invalid_argument("expected an 8-bit, 3-channel image");
  const auto plane = static_cast<std::size_t>(bgr.rows) * static_cast<std::size_t>(bgr.cols);
  std::vector<float> out(3 * plane);
  for (int y = 0; y < bgr.rows; ++y) {
    const auto* row = bgr.ptr<cv::Vec3b>(y);
    for (int x = 0; x < bgr.cols; ++x) {
      const auto i = static_cast<std::size_t>(y) * static_cast<std::size_t>(bgr.cols) +
                     static_cast<std::size_t>(x);
      out[i] = static_cast<float>(row[x][2]) / 255.0F;
      out[plane + i] = static_cast<float>(row[x][1]) / 255.0F;
      out[2 * plane + i] = static_cast<float>(row[x][0]) / 255.0F;
    }
  }
  return out;
}

}  // namespace edgegrasp::detect::tools
