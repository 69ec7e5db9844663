// Hand-made cases for anchors, box coding, NMS, ROI Align, grasp decoding and the parameters file.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <random>

#include "edgegrasp/detect/anchors.hpp"
#include "edgegrasp/detect/box_coder.hpp"
#include "edgegrasp/detect/grasp_decoder.hpp"
#include "edgegrasp/detect/nms.hpp"
#include "edgegrasp/detect/roi_align.hpp"

namespace det = edgegrasp::detect;

TEST(Anchors, Layout_IsYThenXThenSizeThenRatio) {
  det::DetectorParams p;
  const auto a = det::make_anchors(p, 2, 3);
  ASSERT_EQ(a.size(), 2U * 3U * 9U);
  // Cell (0, 0), size 16, ratio 1: a 16x16 box centred at (8, 8).
  EXPECT_FLOAT_EQ(a[0].x1, 0.0F);
  EXPECT_FLOAT_EQ(a[0].y2, 16.0F);
  // Same cell, size 16, ratio 4: w = 32, h = 8.
  EXPECT_FLOAT_EQ(a[2].width(), 32.0F);
  EXPECT_FLOAT_EQ(a[2].height(), 8.0F);
  // Cell (y 1, x 2) starts at index (1 * 3 + 2) * 9 and is centred at (40, 24).
  const auto& c = a[(1 * 3 + 2) * 9];
  EXPECT_FLOAT_EQ(0.5F * (c.x1 + c.x2), 40.0F);
  EXPECT_FLOAT_EQ(0.5F * (c.y1 + c.y2), 24.0F);
}

TEST(BoxCoder, Decode_ZeroDeltaIsTheReferenceAndLogScalesSize) {
  const det::Box ref{10, 20, 30, 60};
  const std::array<float, 4> w{10, 10, 5, 5};
  const auto same = det::decode_box({0, 0, 0, 0}, ref, w, 4.0F);
  EXPECT_FLOAT_EQ(same.x1, 10.0F);
  EXPECT_FLOAT_EQ(same.y2, 60.0F);
  // dx = 10 * 0.5 moves the centre by half a width; dw = 5 * ln 2 doubles the width.
  const auto moved = det::decode_box({5.0F, 0, 5.0F * std::log(2.0F), 0}, ref, w, 4.0F);
  EXPECT_NEAR(moved.x1 + moved.x2, 2.0F * 30.0F, 1e-4);
  EXPECT_NEAR(moved.width(), 40.0F, 1e-4);
  // A huge dw is clamped to the clip before exp.
  const auto clamped = det::decode_box({0, 0, 1000.0F, 0}, ref, {1, 1, 1, 1}, 1.0F);
  EXPECT_NEAR(clamped.width(), 20.0F * std::exp(1.0F), 1e-3);
  const auto clipped = det::clip_box({-5, -5, 400, 300}, 240, 320);
  EXPECT_FLOAT_EQ(clipped.x1, 0.0F);
  EXPECT_FLOAT_EQ(clipped.x2, 320.0F);
  EXPECT_FLOAT_EQ(clipped.y2, 240.0F);
}

TEST(Nms, SuppressesOverlapsAboveThresholdOnly) {
  // Box 1 overlaps box 0 with IoU 81/100; box 2 is disjoint; box 3 overlaps box 0 by 50/150 and
  // box 1 by 45/136.
  const std::vector<det::Box> boxes{
      {0, 0, 10, 10}, {1, 1, 10, 10}, {20, 20, 30, 30}, {5, 0, 15, 10}};
  const std::vector<float> scores{0.9F, 0.8F, 0.7F, 0.95F};
  EXPECT_EQ(det::nms(boxes, scores, 0.5F), (std::vector<int>{3, 0, 2}));
  EXPECT_EQ(det::nms(boxes, scores, 0.3F), (std::vector<int>{3, 2}));
  // Per class, box 3 cannot suppress box 0.
  const std::vector<int> classes{1, 1, 1, 2};
  EXPECT_EQ(det::batched_nms(boxes, scores, classes, 0.3F), (std::vector<int>{3, 0, 2}));
  // A bound keeps the unbounded result's prefix.
  EXPECT_EQ(det::batched_nms(boxes, scores, classes, 0.3F, 2), (std::vector<int>{3, 0}));
  EXPECT_EQ(det::batched_nms(boxes, scores, classes, 0.3F, 0), (std::vector<int>{}));
}

TEST(RoiAlign, LinearFeatureGivesTheBinCentres) {
  // Given a feature map f(y, x) = x and stride 1, each output bin averages the x of its sample
  // points, i.e. the bin centre's x (minus the aligned half-pixel offset).
  det::DetectorParams p;
  p.feature_stride = 1;
  p.roi_size = 2;
  p.roi_sampling_ratio = 2;
  const int h = 8, w = 8;
  std::vector<float> f(static_cast<std::size_t>(h * w));
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) f[static_cast<std::size_t>(y * w + x)] = static_cast<float>(x);
  const std::vector<det::Box> rois{{2, 2, 6, 6}};
  std::vector<float> out(det::roi_align_output_size(p, 1, 1));
  det::roi_align(p, {f, 1, h, w}, rois, out);
  // Bins span x in [1.5, 3.5] and [3.5, 5.5] after the -0.5 offset: centres 2.5 and 4.5.
  EXPECT_NEAR(out[0], 2.5F, 1e-5);
  EXPECT_NEAR(out[1], 4.5F, 1e-5);
  EXPECT_NEAR(out[2], 2.5F, 1e-5);
  std::vector<float> wrong(3);
  EXPECT_THROW(det::roi_align(p, {f, 1, h, w}, rois, wrong), std::invalid_argument);
}

// The optimized ROI Align (taps computed once per ROI) against the plain per-channel reference,
// bit for bit, on random features and ROIs that reach past every border, for both roi_aligned
// settings and both sampling rules (fixed ratio and adaptive).
TEST(RoiAlign, MatchesTheReferenceBitForBit) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> value(-3.0F, 3.0F), coord(-40.0F, 360.0F);
  const int channels = 5, h = 15, w = 20;
  std::vector<float> f(static_cast<std::size_t>(channels * h * w));
  for (auto& v : f) v = value(rng);
  std::vector<det::Box> rois;
  for (int i = 0; i < 40; ++i) {
    float x1 = coord(rng), x2 = coord(rng), y1 = coord(rng) * 0.75F, y2 = coord(rng) * 0.75F;
    if (x2 < x1) std::swap(x1, x2);
    if (y2 < y1) std::swap(y1, y2);
    rois.push_back({x1, y1, x2, y2});
  }
  rois.push_back({100, 100, 100, 100});  // degenerate
  for (const bool aligned : {true, false}) {
    for (const int ratio : {2, 0}) {
      det::DetectorParams p;
      p.feature_stride = 16;
      p.roi_size = 7;
      p.roi_sampling_ratio = ratio;
      p.roi_aligned = aligned;
      std::vector<float> fast(det::roi_align_output_size(p, rois.size(), channels));
      std::vector<float> ref(fast.size());
      det::roi_align(p, {f, channels, h, w}, rois, fast);
      det::roi_align_reference(p, {f, channels, h, w}, rois, ref);
      ASSERT_EQ(std::memcmp(fast.data(), ref.data(), fast.size() * sizeof(float)), 0)
          << "aligned " << aligned << " ratio " << ratio;
      EXPECT_GT(std::count_if(fast.begin(), fast.end(), [](float v) { return v != 0.0F; }),
                static_cast<std::ptrdiff_t>(fast.size() / 2));
    }
  }
}

TEST(GraspDecoder, DropsNonGraspAndUsesTheWinningClassDeltas) {
  det::DetectorParams p;
  p.num_angle_bins = 3;
  const std::vector<det::Proposal> props{{{10, 10, 50, 30}, 0.9F}, {{100, 100, 140, 120}, 0.8F}};
  const int k = p.num_classes();
  std::vector<float> logits(2 * static_cast<std::size_t>(k), 0.0F);
  logits[0] = 5.0F;                                // proposal 0: non-grasp wins
  logits[static_cast<std::size_t>(k) + 2] = 3.0F;  // proposal 1: class 2 wins
  std::vector<float> deltas(2 * 4 * static_cast<std::size_t>(k), 0.0F);
  deltas[(static_cast<std::size_t>(k) + 2) * 4 + 0] = 10.0F * 0.25F;  // dx: a quarter width right
  const auto grasps = det::decode_grasps(p, props, logits, deltas, 240, 320);
  ASSERT_EQ(grasps.size(), 1U);
  EXPECT_EQ(grasps[0].angle_class, 2);
  EXPECT_NEAR(grasps[0].cx, 130.0F, 1e-4);
  EXPECT_NEAR(grasps[0].cy, 110.0F, 1e-4);
  EXPECT_NEAR(grasps[0].angle, 0.0F, 1e-6);  // bin 1 of 3 covers [-30, 30) degrees
  const float expected = std::exp(3.0F) / (std::exp(3.0F) + 3.0F);
  EXPECT_NEAR(grasps[0].score, expected, 1e-6);
  // The grasp came from proposal 1 (proposal 0 was non-grasp).
  std::vector<int> from{7, 7, 7};
  ASSERT_EQ(det::decode_grasps(p, props, logits, deltas, 240, 320, &from).size(), 1U);
  EXPECT_EQ(from, (std::vector<int>{1}));
  EXPECT_THROW(det::decode_grasps(p, props, std::vector<float>(3), deltas, 240, 320),
               std::invalid_argument);
}

TEST(DetectorParams, LoadsTheExportedFileAndRejectsUnknownKeys) {
  const auto dir = std::filesystem::temp_directory_path();
  {
    std::ofstream f(dir / "edgegrasp_params_ok.cfg");
    f << "# c\nnum_angle_bins 7\nanchor_sizes 8.0 24.0\nhead_box_weights 1 2 3 4\nroi_aligned 0\n";
  }
  const auto p = det::load_params(dir / "edgegrasp_params_ok.cfg");
  EXPECT_EQ(p.num_angle_bins, 7);
  EXPECT_EQ(p.anchor_sizes.size(), 2U);
  EXPECT_FLOAT_EQ(p.head_box_weights[3], 4.0F);
  EXPECT_FALSE(p.roi_aligned);
  {
    std::ofstream f(dir / "edgegrasp_params_bad.cfg");
    f << "num_angle_bins 7\nmystery 1\n";
  }
  EXPECT_THROW(det::load_params(dir / "edgegrasp_params_bad.cfg"), std::runtime_error);
  {
    std::ofstream f(dir / "edgegrasp_params_nan.cfg");
    f << "rpn_nms_iou abc\n";
  }
  EXPECT_THROW(det::load_params(dir / "edgegrasp_params_nan.cfg"), std::runtime_error);
  EXPECT_THROW(det::load_params(dir / "missing_edgegrasp.cfg"), std::runtime_error);
}
