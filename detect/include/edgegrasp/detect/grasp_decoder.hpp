#pragma once
// Grasps from the ROI head's outputs (graph 2): per proposal the most confident class wins; the
// non-grasp class (0) is dropped; the box is decoded with that class's deltas and clipped; the
// angle is the bin's centre; per-class NMS; by descending score, at most max_grasps.
#include <span>
#include <vector>

#include "edgegrasp/detect/grasp.hpp"
#include "edgegrasp/detect/proposals.hpp"

namespace edgegrasp::detect {

float angle_of_class(const DetectorParams& p, int angle_class);

// cls_logits: [N, num_classes]; bbox_deltas: [N, 4 * num_classes]; N = proposals.size().
// With `proposal_of`, it receives for each returned grasp the index of the proposal it was
// refined from (the region the grasp belongs to).
std::vector<Grasp> decode_grasps(const DetectorParams& p, std::span<const Proposal> proposals,
                                 std::span<const float> cls_logits,
                                 std::span<const float> bbox_deltas, int image_h, int image_w,
                                 std::vector<int>* proposal_of = nullptr);

}  // namespace edgegrasp::detect
