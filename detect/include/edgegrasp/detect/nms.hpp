#pragma once
// Greedy non-maximum suppression as torchvision.ops.nms: visit boxes by descending score, drop
// every later box whose IoU with a kept one exceeds `iou_threshold`.
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "edgegrasp/detect/box.hpp"

namespace edgegrasp::detect {

// Indices of kept boxes, by descending score. With max_keep the search stops once that many are
// kept: the result is the first max_keep indices of the unbounded one, found without visiting the
// rest (the RPN keeps 100 of 1000).
std::vector<int> nms(std::span<const Box> boxes, std::span<const float> scores, float iou_threshold,
                     std::size_t max_keep = SIZE_MAX);
// The same within each class only (torchvision.ops.batched_nms); kept indices by descending score.
std::vector<int> batched_nms(std::span<const Box> boxes, std::span<const float> scores,
                             std::span<const int> classes, float iou_threshold,
                             std::size_t max_keep = SIZE_MAX);

}  // namespace edgegrasp::detect
