#pragma once
// Greedy non-maximum suppression as torchvision.ops.nms: visit boxes by descending score, drop
// every later box whose IoU with a kept one exceeds `iou_threshold`.
#include <span>
#include <vector>

#include "edgegrasp/server/detect/box.hpp"

namespace edgegrasp::server::detect {

// Indices of kept boxes, by descending score.
std::vector<int> nms(std::span<const Box> boxes, std::span<const float> scores,
                     float iou_threshold);
// The same within each class only (torchvision.ops.batched_nms); kept indices by descending score.
std::vector<int> batched_nms(std::span<const Box> boxes, std::span<const float> scores,
                             std::span<const int> classes, float iou_threshold);

}  // namespace edgegrasp::server::detect
