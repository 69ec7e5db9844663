#include "edgegrasp/detect/anchors.hpp"

#include <cmath>

namespace edgegrasp::detect {

std::vector<Box> make_anchors(const DetectorParams& p, int feat_h, int feat_w) {
  std::vector<Box> cell;
  for (float size : p.anchor_sizes) {
    for (float ratio : p.anchor_ratios) {
      const float w = size * std::sqrt(ratio);
      const float h = size / std::sqrt(ratio);
      cell.push_back({-w / 2.0F, -h / 2.0F, w / 2.0F, h / 2.0F});
    }
  }
  std::vector<Box> out;
  out.reserve(static_cast<std::size_t>(feat_h) * static_cast<std::size_t>(feat_w) * cell.size());
  const auto stride = static_cast<float>(p.feature_stride);
  for (int y = 0; y < feat_h; ++y) {
    const float cy = (static_cast<float>(y) + 0.5F) * stride;
    for (int x = 0; x < feat_w; ++x) {
      const float cx = (static_cast<float>(x) + 0.5F) * stride;
      for (const Box& a : cell) out.push_back({cx + a.x1, cy + a.y1, cx + a.x2, cy + a.y2});
    }
  }
  return out;
}

}  // namespace edgegrasp::detect
