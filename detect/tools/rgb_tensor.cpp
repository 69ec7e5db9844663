#include "rgb_tensor.hpp"

#include <stdexcept>

#include "edgegrasp/detect/image_tensor.hpp"

namespace edgegrasp::detect::tools {

std::vector<float> bgr_to_nchw_rgb(const cv::Mat& bgr) {
  if (bgr.type() != CV_8UC3) throw std::invalid_argument("expected an 8-bit, 3-channel image");
  const auto plane = static_cast<std::size_t>(bgr.rows) * static_cast<std::size_t>(bgr.cols);
  std::vector<float> out(3 * plane);
  // detect's one conversion, the server's and the edge's (x · (1/255), as they compute it).
  detect::to_planar_unit(bgr.ptr<std::uint8_t>(0), static_cast<std::size_t>(bgr.rows),
                         static_cast<std::size_t>(bgr.cols), bgr.step[0],
                         detect::ChannelOrder::kBgr, out.data());
  return out;
}

}  // namespace edgegrasp::detect::tools
