#pragma once
// The detector's post-processing parameters: the defaults equal training/detector/config.py's;
// export writes the trained model's values to models/detector/detector.cfg.
#include <array>
#include <filesystem>
#include <vector>

namespace edgegrasp::detect {

struct DetectorParams {
  int input_height = 240;
  int input_width = 320;
  int feature_stride = 16;
  int feature_channels = 128;
  int num_angle_bins = 19;  // classes: 0 = non-grasp, 1..num_angle_bins = angle bins
  std::vector<float> anchor_sizes{16.0F, 32.0F, 64.0F};
  std::vector<float> anchor_ratios{1.0F, 2.0F, 4.0F};
  std::array<float, 4> rpn_box_weights{1.0F, 1.0F, 1.0F, 1.0F};
  std::array<float, 4> head_box_weights{10.0F, 10.0F, 5.0F, 5.0F};
  float box_clip = 4.135166556742356F;  // log(1000 / 16)
  int pre_nms_top_n = 1000;
  int post_nms_top_n = 100;
  float rpn_nms_iou = 0.7F;
  float min_box_size = 1e-3F;
  int roi_size = 7;
  int roi_sampling_ratio = 2;
  bool roi_aligned = true;
  float grasp_nms_iou = 0.3F;
  int max_grasps = 50;

  int num_classes() const { return num_angle_bins + 1; }
  int num_anchors() const { return static_cast<int>(anchor_sizes.size() * anchor_ratios.size()); }
};

// Reads `key value...` lines (# comments); unknown keys and malformed values throw
// std::runtime_error naming the line, so a model/param mismatch never passes silently.
DetectorParams load_params(const std::filesystem::path& path);

}  // namespace edgegrasp::detect
