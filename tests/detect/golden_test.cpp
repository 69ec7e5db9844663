// detect/ against PyTorch (training/detector/postprocess.py) on the golden images: the same
// proposals, the same ROI Align features and the same grasps from the same graph outputs.
#include <gtest/gtest.h>

#include <cmath>

#include "edgegrasp/detect/grasp_decoder.hpp"
#include "edgegrasp/detect/params.hpp"
#include "edgegrasp/detect/proposals.hpp"
#include "edgegrasp/detect/roi_align.hpp"
#include "golden.hpp"

namespace det = edgegrasp::detect;

namespace {

class DetectGolden : public ::testing::TestWithParam<int> {
 protected:
  static void SetUpTestSuite() {
    tensors_ = new std::map<std::string, golden::Tensor>(golden::load_all());
    params_ = new det::DetectorParams(det::load_params(golden::dir() / "detector.cfg"));
  }
  static void TearDownTestSuite() {
    delete tensors_;
    delete params_;
  }
  const golden::Tensor& t(const std::string& name) const {
    return tensors_->at("image" + std::to_string(GetParam()) + "_" + name);
  }
  std::vector<det::Proposal> golden_proposals() const {
    const auto& boxes = t("proposals").data;
    const auto& scores = t("proposal_scores").data;
    std::vector<det::Proposal> out;
    for (std::size_t i = 0; i < scores.size(); ++i) {
      out.push_back(
          {{boxes[4 * i], boxes[4 * i + 1], boxes[4 * i + 2], boxes[4 * i + 3]}, scores[i]});
    }
    return out;
  }
  static std::map<std::string, golden::Tensor>* tensors_;
  static det::DetectorParams* params_;
};

std::map<std::string, golden::Tensor>* DetectGolden::tensors_ = nullptr;
det::DetectorParams* DetectGolden::params_ = nullptr;

constexpr int kHeight = 240;
constexpr int kWidth = 320;

}  // namespace

TEST_P(DetectGolden, Proposals_MatchPyTorch) {
  const auto& feat = t("features");
  const auto got = det::make_proposals(*params_, t("rpn_logits").data, t("rpn_deltas").data,
                                       static_cast<int>(feat.shape[2]),
                                       static_cast<int>(feat.shape[3]), kHeight, kWidth);
  const auto want = golden_proposals();
  ASSERT_EQ(got.size(), want.size());
  for (std::size_t i = 0; i < got.size(); ++i) {
    EXPECT_NEAR(got[i].box.x1, want[i].box.x1, 1e-3) << "proposal " << i;
    EXPECT_NEAR(got[i].box.y1, want[i].box.y1, 1e-3) << "proposal " << i;
    EXPECT_NEAR(got[i].box.x2, want[i].box.x2, 1e-3) << "proposal " << i;
    EXPECT_NEAR(got[i].box.y2, want[i].box.y2, 1e-3) << "proposal " << i;
    EXPECT_NEAR(got[i].score, want[i].score, 1e-5) << "proposal " << i;
  }
}

TEST_P(DetectGolden, RoiAlign_MatchesTorchvision) {
  const auto& feat = t("features");
  const auto& pooled = t("pooled");
  const auto proposals = golden_proposals();
  std::vector<det::Box> rois;
  for (std::size_t i = 0; i < static_cast<std::size_t>(pooled.shape[0]); ++i)
    rois.push_back(proposals[i].box);
  const auto channels = static_cast<int>(feat.shape[1]);
  std::vector<float> out(det::roi_align_output_size(*params_, rois.size(), channels));
  det::roi_align(
      *params_,
      {feat.data, channels, static_cast<int>(feat.shape[2]), static_cast<int>(feat.shape[3])}, rois,
      out);
  ASSERT_EQ(out.size(), pooled.data.size());
  float max_err = 0.0F;
  for (std::size_t i = 0; i < out.size(); ++i)
    max_err = std::max(max_err, std::abs(out[i] - pooled.data[i]));
  EXPECT_LT(max_err, 1e-4F);
}

TEST_P(DetectGolden, Grasps_MatchPyTorch) {
  const auto got = det::decode_grasps(*params_, golden_proposals(), t("cls_logits").data,
                                      t("bbox_deltas").data, kHeight, kWidth);
  const auto& g = t("grasps").data;
  const auto& scores = t("scores").data;
  const auto& classes = t("classes").data;
  ASSERT_EQ(got.size(), scores.size());
  for (std::size_t i = 0; i < got.size(); ++i) {
    EXPECT_NEAR(got[i].cx, g[5 * i], 1e-3) << "grasp " << i;
    EXPECT_NEAR(got[i].cy, g[5 * i + 1], 1e-3) << "grasp " << i;
    EXPECT_NEAR(got[i].width, g[5 * i + 2], 1e-3) << "grasp " << i;
    EXPECT_NEAR(got[i].height, g[5 * i + 3], 1e-3) << "grasp " << i;
    EXPECT_NEAR(got[i].angle, g[5 * i + 4], 1e-5) << "grasp " << i;
    EXPECT_NEAR(got[i].score, scores[i], 1e-5) << "grasp " << i;
    EXPECT_EQ(got[i].angle_class, static_cast<int>(classes[i])) << "grasp " << i;
  }
}

INSTANTIATE_TEST_SUITE_P(GoldenImages, DetectGolden, ::testing::Values(0, 1));
