#include "edgegrasp/server/detect/roi_align.hpp"

#include <cmath>
#include <stdexcept>

namespace edgegrasp::server::detect {

namespace {

// Bilinear sample of one channel with torchvision's border rules: zero beyond one pixel outside,
// clamped to the edge inside that band.
float bilinear(const float* plane, int height, int width, float y, float x) {
  if (y < -1.0F || y > static_cast<float>(height) || x < -1.0F || x > static_cast<float>(width)) {
    return 0.0F;
  }
  y = std::max(y, 0.0F);
  x = std::max(x, 0.0F);
  int y_low = static_cast<int>(y);
  int x_low = static_cast<int>(x);
  int y_high = 0;
  int x_high = 0;
  if (y_low >= height - 1) {
    y_high = y_low = height - 1;
    y = static_cast<float>(y_low);
  } else {
    y_high = y_low + 1;
  }
  if (x_low >= width - 1) {
    x_high = x_low = width - 1;
    x = static_cast<float>(x_low);
  } else {
    x_high = x_low + 1;
  }
  const float ly = y - static_cast<float>(y_low);
  const float lx = x - static_cast<float>(x_low);
  const float hy = 1.0F - ly;
  const float hx = 1.0F - lx;
  auto at = [&](int yy, int xx) {
    return plane[static_cast<std::size_t>(yy) * static_cast<std::size_t>(width) +
                 static_cast<std::size_t>(xx)];
  };
  return hy * hx * at(y_low, x_low) + hy * lx * at(y_low, x_high) + ly * hx * at(y_high, x_low) +
         ly * lx * at(y_high, x_high);
}

}  // namespace

std::size_t roi_align_output_size(const DetectorParams& p, std::size_t rois, int channels) {
  const auto s = static_cast<std::size_t>(p.roi_size);
  return rois * static_cast<std::size_t>(channels) * s * s;
}

void roi_align(const DetectorParams& p, const FeatureMap& f, std::span<const Box> rois,
               std::span<float> out) {
  const auto plane = static_cast<std::size_t>(f.height) * static_cast<std::size_t>(f.width);
  if (f.data.size() != static_cast<std::size_t>(f.channels) * plane) {
    throw std::invalid_argument("roi_align: feature buffer does not match its shape");
  }
  if (out.size() != roi_align_output_size(p, rois.size(), f.channels)) {
    throw std::invalid_argument("roi_align: output buffer has the wrong size");
  }
  const int pooled = p.roi_size;
  const float scale = 1.0F / static_cast<float>(p.feature_stride);
  const float offset = p.roi_aligned ? 0.5F : 0.0F;
  float* dst = out.data();
  for (const Box& roi : rois) {
    const float start_x = roi.x1 * scale - offset;
    const float start_y = roi.y1 * scale - offset;
    float roi_w = roi.x2 * scale - offset - start_x;
    float roi_h = roi.y2 * scale - offset - start_y;
    if (!p.roi_aligned) {
      roi_w = std::max(roi_w, 1.0F);
      roi_h = std::max(roi_h, 1.0F);
    }
    const float bin_h = roi_h / static_cast<float>(pooled);
    const float bin_w = roi_w / static_cast<float>(pooled);
    const int grid_h = p.roi_sampling_ratio > 0
                           ? p.roi_sampling_ratio
                           : static_cast<int>(std::ceil(roi_h / static_cast<float>(pooled)));
    const int grid_w = p.roi_sampling_ratio > 0
                           ? p.roi_sampling_ratio
                           : static_cast<int>(std::ceil(roi_w / static_cast<float>(pooled)));
    const auto count = static_cast<float>(std::max(grid_h * grid_w, 1));
    for (int ch = 0; ch < f.channels; ++ch) {
      const float* src = f.data.data() + static_cast<std::size_t>(ch) * plane;
      for (int out_y = 0; out_y < pooled; ++out_y) {
        for (int out_x = 0; out_x < pooled; ++out_x) {
          float sum = 0.0F;
          for (int iy = 0; iy < grid_h; ++iy) {
            const float y = start_y + static_cast<float>(out_y) * bin_h +
                            (static_cast<float>(iy) + 0.5F) * bin_h / static_cast<float>(grid_h);
            for (int ix = 0; ix < grid_w; ++ix) {
              const float x = start_x + static_cast<float>(out_x) * bin_w +
                              (static_cast<float>(ix) + 0.5F) * bin_w / static_cast<float>(grid_w);
              sum += bilinear(src, f.height, f.width, y, x);
            }
          }
          *dst++ = sum / count;
        }
      }
    }
  }
}

}  // namespace edgegrasp::server::detect
