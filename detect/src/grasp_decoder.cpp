#include "edgegrasp/detect/grasp_decoder.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include "edgegrasp/detect/box_coder.hpp"
#include "edgegrasp/detect/nms.hpp"

namespace edgegrasp::detect {

float angle_of_class(const DetectorParams& p, int angle_class) {
  const double bin = std::numbers::pi / p.num_angle_bins;
  return static_cast<float>(-0.5 * std::numbers::pi + (angle_class - 1 + 0.5) * bin);
}

std::vector<Grasp> decode_grasps(const DetectorParams& p, std::span<const Proposal> proposals,
                                 std::span<const float> cls_logits,
                                 std::span<const float> bbox_deltas, int image_h, int image_w,
                                 std::vector<int>* proposal_of) {
  const auto classes = static_cast<std::size_t>(p.num_classes());
  if (cls_logits.size() != proposals.size() * classes ||
      bbox_deltas.size() != proposals.size() * 4 * classes) {
    throw std::invalid_argument("decode_grasps: head outputs do not match the proposal count");
  }
  std::vector<Box> boxes;
  std::vector<float> scores;
  std::vector<int> labels;
  std::vector<int> source;  // proposal index of each candidate
  for (std::size_t n = 0; n < proposals.size(); ++n) {
    const float* logits = cls_logits.data() + n * classes;
    // Softmax probability of the arg-max class: 1 / sum(exp(l_k - l_max)).
    const auto best = static_cast<std::size_t>(std::max_element(logits, logits + classes) - logits);
    if (best == 0) continue;  // the non-grasp class wins
    float denom = 0.0F;
    for (std::size_t c = 0; c < classes; ++c) denom += std::exp(logits[c] - logits[best]);
    const float* d = bbox_deltas.data() + (n * classes + best) * 4;
    const Box b = clip_box(
        decode_box({d[0], d[1], d[2], d[3]}, proposals[n].box, p.head_box_weights, p.box_clip),
        image_h, image_w);
    boxes.push_back(b);
    scores.push_back(1.0F / denom);
    labels.push_back(static_cast<int>(best));
    source.push_back(static_cast<int>(n));
  }
  const std::vector<int> keep = batched_nms(boxes, scores, labels, p.grasp_nms_iou);
  std::vector<Grasp> out;
  const auto n = std::min(keep.size(), static_cast<std::size_t>(std::max(0, p.max_grasps)));
  if (proposal_of != nullptr) proposal_of->clear();
  for (std::size_t i = 0; i < n; ++i) {
    const auto j = static_cast<std::size_t>(keep[i]);
    if (proposal_of != nullptr) proposal_of->push_back(source[j]);
    const Box& b = boxes[j];
    out.push_back({0.5F * (b.x1 + b.x2), 0.5F * (b.y1 + b.y2), b.width(), b.height(),
                   angle_of_class(p, labels[j]), scores[j], labels[j]});
  }
  return out;
}

}  // namespace edgegrasp::detect
