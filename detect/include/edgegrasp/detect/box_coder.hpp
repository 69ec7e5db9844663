#pragma once
// (dx, dy, dw, dh) box deltas relative to a reference box, divided by per-coordinate weights;
// dw and dh are clamped to `clip` before exp (torchvision's BoxCoder.decode).
#include <array>

#include "edgegrasp/detect/box.hpp"

namespace edgegrasp::detect {

Box decode_box(const std::array<float, 4>& delta, const Box& ref,
               const std::array<float, 4>& weights, float clip);
Box clip_box(const Box& b, int height, int width);

}  // namespace edgegrasp::detect
