#include "edgegrasp/detect/nms.hpp"

#include <algorithm>
#include <numeric>
#include <stdexcept>

namespace edgegrasp::detect {

namespace {

std::vector<int> by_descending_score(std::span<const float> scores) {
  std::vector<int> order(scores.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
    return scores[static_cast<std::size_t>(a)] > scores[static_cast<std::size_t>(b)];
  });
  return order;
}

}  // namespace

std::vector<int> nms(std::span<const Box> boxes, std::span<const float> scores, float iou_threshold,
                     std::size_t max_keep) {
  return batched_nms(boxes, scores, {}, iou_threshold, max_keep);
}

std::vector<int> batched_nms(std::span<const Box> boxes, std::span<const float> scores,
                             std::span<const int> classes, float iou_threshold,
                             std::size_t max_keep) {
  if (boxes.size() != scores.size() || (!classes.empty() && classes.size() != boxes.size())) {
    throw std::invalid_argument("nms: boxes, scores and classes differ in length");
  }
  const std::vector<int> order = by_descending_score(scores);
  std::vector<char> suppressed(boxes.size(), 0);
  std::vector<int> keep;
  for (std::size_t oi = 0; oi < order.size() && keep.size() < max_keep; ++oi) {
    const auto i = static_cast<std::size_t>(order[oi]);
    if (suppressed[i] != 0) continue;
    keep.push_back(order[oi]);
    for (std::size_t oj = oi + 1; oj < order.size(); ++oj) {
      const auto j = static_cast<std::size_t>(order[oj]);
      if (suppressed[j] != 0) continue;
      if (!classes.empty() && classes[i] != classes[j]) continue;
      if (iou(boxes[i], boxes[j]) > iou_threshold) suppressed[j] = 1;
    }
  }
  return keep;
}

}  // namespace edgegrasp::detect
