#pragma once
// Region proposals from the RPN's outputs (graph 1): top-k by logit, decode against the anchors,
// clip to the image, drop boxes thinner than min_box_size, NMS, keep post_nms_top_n.
#include <span>
#include <vector>

#include "edgegrasp/detect/box.hpp"
#include "edgegrasp/detect/params.hpp"

namespace edgegrasp::detect {

struct Proposal {
  Box box;
  float score;  // sigmoid of the objectness logit
};

// rpn_logits: [A, feat_h, feat_w]; rpn_deltas: [4A, feat_h, feat_w] (channel = a * 4 + k), as the
// graph emits them for one image. Throws std::invalid_argument on size mismatches.
std::vector<Proposal> make_proposals(const DetectorParams& p, std::span<const float> rpn_logits,
                                     std::span<const float> rpn_deltas, int feat_h, int feat_w,
                                     int image_h, int image_w);

}  // namespace edgegrasp::detect
