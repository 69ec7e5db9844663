#include "edgegrasp/detect/proposals.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>
#include <string>

#include "edgegrasp/detect/anchors.hpp"
#include "edgegrasp/detect/box_coder.hpp"
#include "edgegrasp/detect/nms.hpp"

namespace edgegrasp::detect {

std::vector<Proposal> make_proposals(const DetectorParams& p, std::span<const float> rpn_logits,
                                     std::span<const float> rpn_deltas, int feat_h, int feat_w,
                                     int image_h, int image_w) {
  const auto cells = static_cast<std::size_t>(feat_h) * static_cast<std::size_t>(feat_w);
  const auto anchors_per_cell = static_cast<std::size_t>(p.num_anchors());
  const std::size_t count = cells * anchors_per_cell;
  if (rpn_logits.size() != count || rpn_deltas.size() != 4 * count) {
    throw std::invalid_argument("make_proposals: expected " + std::to_string(count) +
                                " logits and " + std::to_string(4 * count) + " deltas, got " +
                                std::to_string(rpn_logits.size()) + " and " +
                                std::to_string(rpn_deltas.size()));
  }
  const std::vector<Box> anchors = make_anchors(p, feat_h, feat_w);
  // Anchor index (cell, a) reads channel a of the logits and channels 4a..4a+3 of the deltas.
  auto logit_of = [&](std::size_t idx) {
    return rpn_logits[(idx % anchors_per_cell) * cells + idx / anchors_per_cell];
  };
  std::vector<int> order(count);
  std::iota(order.begin(), order.end(), 0);
  const auto k = std::min(count, static_cast<std::size_t>(std::max(0, p.pre_nms_top_n)));
  std::partial_sort(order.begin(), order.begin() + static_cast<std::ptrdiff_t>(k), order.end(),
                    [&](int a, int b) {
                      const float la = logit_of(static_cast<std::size_t>(a));
                      const float lb = logit_of(static_cast<std::size_t>(b));
                      return la > lb || (la == lb && a < b);
                    });
  std::vector<Box> boxes;
  std::vector<float> scores;
  boxes.reserve(k);
  scores.reserve(k);
  for (std::size_t r = 0; r < k; ++r) {
    const auto idx = static_cast<std::size_t>(order[r]);
    const std::size_t a = idx % anchors_per_cell;
    const std::size_t cell = idx / anchors_per_cell;
    const std::array<float, 4> delta{
        rpn_deltas[(a * 4 + 0) * cells + cell], rpn_deltas[(a * 4 + 1) * cells + cell],
        rpn_deltas[(a * 4 + 2) * cells + cell], rpn_deltas[(a * 4 + 3) * cells + cell]};
    const Box b =
        clip_box(decode_box(delta, anchors[idx], p.rpn_box_weights, p.box_clip), image_h, image_w);
    if (b.width() < p.min_box_size || b.height() < p.min_box_size) continue;
    boxes.push_back(b);
    scores.push_back(1.0F / (1.0F + std::exp(-logit_of(idx))));
  }
  const auto top_n = static_cast<std::size_t>(std::max(0, p.post_nms_top_n));
  const std::vector<int> keep = nms(boxes, scores, p.rpn_nms_iou, top_n);
  std::vector<Proposal> out;
  const auto n = std::min(keep.size(), top_n);
  out.reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    const auto j = static_cast<std::size_t>(keep[i]);
    out.push_back({boxes[j], scores[j]});
  }
  return out;
}

}  // namespace edgegrasp::detect
