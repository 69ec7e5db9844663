#pragma once
// Axis-aligned boxes in input pixels (x1, y1, x2, y2), torchvision's box semantics: area is
// (x2 - x1) * (y2 - y1), no +1.
#include <algorithm>

namespace edgegrasp::detect {

struct Box {
  float x1 = 0.0F, y1 = 0.0F, x2 = 0.0F, y2 = 0.0F;
  float width() const { return x2 - x1; }
  float height() const { return y2 - y1; }
  float area() const { return width() * height(); }
};

inline float iou(const Box& a, const Box& b) {
  const float w = std::max(0.0F, std::min(a.x2, b.x2) - std::max(a.x1, b.x1));
  const float h = std::max(0.0F, std::min(a.y2, b.y2) - std::max(a.y1, b.y1));
  const float inter = w * h;
  const float uni = a.area() + b.area() - inter;
  return uni > 0.0F ? inter / uni : 0.0F;
}

}  // namespace edgegrasp::detect
