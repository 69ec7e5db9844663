#pragma once
// Anchors on the feature grid, ordered (y, x, a): index = (y * feat_w + x) * A + a, with
// a = size_index * ratios + ratio_index; centre ((x + 0.5) * stride, (y + 0.5) * stride),
// w = size * sqrt(ratio), h = size / sqrt(ratio).
#include <vector>

#include "edgegrasp/detect/box.hpp"
#include "edgegrasp/detect/params.hpp"

namespace edgegrasp::detect {

std::vector<Box> make_anchors(const DetectorParams& p, int feat_h, int feat_w);

}  // namespace edgegrasp::detect
