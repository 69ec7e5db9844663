// LibTorch end to end: models/detector's TorchScript graphs and the C++ post-processing give the
// golden grasps that PyTorch computed for the same image at export time.
#include "torch_grasp_detector.hpp"

#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>

#include "golden.hpp"
#include "rgb_tensor.hpp"

namespace det = edgegrasp::detect;

TEST(TorchGraspDetector, GoldenImage_GivesTheExportedGrasps) {
  const auto tensors = golden::load_all();
  det::tools::TorchGraspDetector detector(EDGEGRASP_MODEL_DIR);
  const cv::Mat bgr = cv::imread((golden::dir() / "image0.png").string(), cv::IMREAD_COLOR);
  ASSERT_FALSE(bgr.empty());
  const auto trace = detector.detect(det::tools::bgr_to_nchw_rgb(bgr), bgr.rows, bgr.cols);
  const auto& want = tensors.at("image0_grasps").data;
  const auto& scores = tensors.at("image0_scores").data;
  ASSERT_EQ(trace.grasps.size(), scores.size());
  for (std::size_t i = 0; i < trace.grasps.size(); ++i) {
    EXPECT_NEAR(trace.grasps[i].cx, want[5 * i], 1e-2) << i;
    EXPECT_NEAR(trace.grasps[i].cy, want[5 * i + 1], 1e-2) << i;
    EXPECT_NEAR(trace.grasps[i].angle, want[5 * i + 4], 1e-4) << i;
    EXPECT_NEAR(trace.grasps[i].score, scores[i], 1e-4) << i;
  }
}

TEST(TorchGraspDetector, MissingModelFolder_Throws) {
  EXPECT_THROW(det::tools::TorchGraspDetector("/nonexistent/edgegrasp/models"), std::runtime_error);
}
