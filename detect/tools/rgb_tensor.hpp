#pragma once
// An 8-bit BGR OpenCV image as the detector's input: float32 NCHW RGB in [0, 1].
#include <opencv2/core.hpp>
#include <vector>

namespace edgegrasp::detect::tools {

// Returns 3 * rows * cols floats, channel planes R, G, B.
std::vector<float> bgr_to_nchw_rgb(const cv::Mat& bgr);

}  // namespace edgegrasp::detect::tools
