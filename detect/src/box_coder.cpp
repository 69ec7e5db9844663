#include "edgegrasp/detect/box_coder.hpp"

#include <algorithm>
#include <cmath>

namespace edgegrasp::detect {

Box decode_box(const std::array<float, 4>& delta, const Box& ref,
               const std::array<float, 4>& weights, float clip) {
  const float w = ref.width();
  const float h = ref.height();
  const float cx = ref.x1 + 0.5F * w;
  const float cy = ref.y1 + 0.5F * h;
  const float dx = delta[0] / weights[0];
  const float dy = delta[1] / weights[1];
  const float dw = std::min(delta[2] / weights[2], clip);
  const float dh = std::min(delta[3] / weights[3], clip);
  const float pcx = dx * w + cx;
  const float pcy = dy * h + cy;
  const float pw = std::exp(dw) * w;
  const float ph = std::exp(dh) * h;
  return {pcx - 0.5F * pw, pcy - 0.5F * ph, pcx + 0.5F * pw, pcy + 0.5F * ph};
}

Box clip_box(const Box& b, int height, int width) {
  const auto w = static_cast<float>(width);
  const auto h = static_cast<float>(height);
  return {std::clamp(b.x1, 0.0F, w), std::clamp(b.y1, 0.0F, h), std::clamp(b.x2, 0.0F, w),
          std::clamp(b.y2, 0.0F, h)};
}

}  // namespace edgegrasp::detect
