#include "edgegrasp/detect/roi_align.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <vector>

namespace edgegrasp::detect {

namespace {

void check_sizes(const DetectorParams& p, const FeatureMap& f, std::size_t rois,
                 std::span<float> out) {
  const auto plane = static_cast<std::size_t>(f.height) * static_cast<std::size_t>(f.width);
  if (f.data.size() != static_cast<std::size_t>(f.channels) * plane) {
    throw std::invalid_argument("roi_align: feature buffer does not match its shape");
  }
  if (out.size() != roi_align_output_size(p, rois, f.channels)) {
    throw std::invalid_argument("roi_align: output buffer has the wrong size");
  }
}

// One bilinear sample point: the four neighbours in a [height, width] plane and their weights,
// with torchvision's border rules (zero beyond one pixel outside, clamped to the edge inside).
struct Tap {
  std::uint32_t i00, i01, i10, i11;
  float w00, w01, w10, w11;
};

Tap make_tap(int height, int width, float y, float x) {
  if (y < -1.0F || y > static_cast<float>(height) || x < -1.0F || x > static_cast<float>(width)) {
    return {0, 0, 0, 0, 0.0F, 0.0F, 0.0F, 0.0F};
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
  auto idx = [&](int yy, int xx) { return static_cast<std::uint32_t>(yy * width + xx); };
  return {idx(y_low, x_low),
          idx(y_low, x_high),
          idx(y_high, x_low),
          idx(y_high, x_high),
          hy * hx,
          hy * lx,
          ly * hx,
          ly * lx};
}

float sample(const float* plane, const Tap& t) {
  return t.w00 * plane[t.i00] + t.w01 * plane[t.i01] + t.w10 * plane[t.i10] + t.w11 * plane[t.i11];
}

// How one ROI is divided: roi_size² bins of grid_h × grid_w sample points each.
struct RoiGrid {
  float start_x, start_y, bin_h, bin_w;
  int grid_h, grid_w;
  float count;  // samples per bin (at least 1)

  [[nodiscard]] float y(int out_y, int iy) const {
    return start_y + static_cast<float>(out_y) * bin_h +
           (static_cast<float>(iy) + 0.5F) * bin_h / static_cast<float>(grid_h);
  }
  [[nodiscard]] float x(int out_x, int ix) const {
    return start_x + static_cast<float>(out_x) * bin_w +
           (static_cast<float>(ix) + 0.5F) * bin_w / static_cast<float>(grid_w);
  }
};

RoiGrid roi_grid(const DetectorParams& p, const Box& roi) {
  const int pooled = p.roi_size;
  const float scale = 1.0F / static_cast<float>(p.feature_stride);
  const float offset = p.roi_aligned ? 0.5F : 0.0F;
  RoiGrid g{};
  g.start_x = roi.x1 * scale - offset;
  g.start_y = roi.y1 * scale - offset;
  float roi_w = roi.x2 * scale - offset - g.start_x;
  float roi_h = roi.y2 * scale - offset - g.start_y;
  if (!p.roi_aligned) {
    roi_w = std::max(roi_w, 1.0F);
    roi_h = std::max(roi_h, 1.0F);
  }
  g.bin_h = roi_h / static_cast<float>(pooled);
  g.bin_w = roi_w / static_cast<float>(pooled);
  g.grid_h = p.roi_sampling_ratio > 0
                 ? p.roi_sampling_ratio
                 : static_cast<int>(std::ceil(roi_h / static_cast<float>(pooled)));
  g.grid_w = p.roi_sampling_ratio > 0
                 ? p.roi_sampling_ratio
                 : static_cast<int>(std::ceil(roi_w / static_cast<float>(pooled)));
  g.count = static_cast<float>(std::max(g.grid_h * g.grid_w, 1));
  return g;
}

}  // namespace

std::size_t roi_align_output_size(const DetectorParams& p, std::size_t rois, int channels) {
  const auto s = static_cast<std::size_t>(p.roi_size);
  return rois * static_cast<std::size_t>(channels) * s * s;
}

// The plain loop: every channel recomputes every sample point.
void roi_align_reference(const DetectorParams& p, const FeatureMap& f, std::span<const Box> rois,
                         std::span<float> out) {
  check_sizes(p, f, rois.size(), out);
  const auto plane = static_cast<std::size_t>(f.height) * static_cast<std::size_t>(f.width);
  const int pooled = p.roi_size;
  float* dst = out.data();
  for (const Box& roi : rois) {
    const RoiGrid g = roi_grid(p, roi);
    for (int ch = 0; ch < f.channels; ++ch) {
      const float* src = f.data.data() + static_cast<std::size_t>(ch) * plane;
      for (int out_y = 0; out_y < pooled; ++out_y) {
        for (int out_x = 0; out_x < pooled; ++out_x) {
          float sum = 0.0F;
          for (int iy = 0; iy < g.grid_h; ++iy) {
            for (int ix = 0; ix < g.grid_w; ++ix) {
              sum += sample(src, make_tap(f.height, f.width, g.y(out_y, iy), g.x(out_x, ix)));
            }
          }
          *dst++ = sum / g.count;
        }
      }
    }
  }
}

// The same arithmetic (bit-identical: the same weights, the same order of additions), with each
// ROI's taps computed once for all channels.
void roi_align(const DetectorParams& p, const FeatureMap& f, std::span<const Box> rois,
               std::span<float> out) {
  check_sizes(p, f, rois.size(), out);
  const auto plane = static_cast<std::size_t>(f.height) * static_cast<std::size_t>(f.width);
  const int pooled = p.roi_size;
  const auto bins = static_cast<std::size_t>(pooled) * static_cast<std::size_t>(pooled);
  std::vector<Tap> taps;
  float* dst = out.data();
  for (const Box& roi : rois) {
    const RoiGrid g = roi_grid(p, roi);
    const auto per_bin = static_cast<std::size_t>(std::max(g.grid_h, 0) * std::max(g.grid_w, 0));
    taps.clear();
    for (int out_y = 0; out_y < pooled; ++out_y) {
      for (int out_x = 0; out_x < pooled; ++out_x) {
        for (int iy = 0; iy < g.grid_h; ++iy) {
          for (int ix = 0; ix < g.grid_w; ++ix) {
            taps.push_back(make_tap(f.height, f.width, g.y(out_y, iy), g.x(out_x, ix)));
          }
        }
      }
    }
    for (int ch = 0; ch < f.channels; ++ch) {
      const float* src = f.data.data() + static_cast<std::size_t>(ch) * plane;
      const Tap* t = taps.data();
      for (std::size_t b = 0; b < bins; ++b) {
        float sum = 0.0F;
        for (std::size_t k = 0; k < per_bin; ++k) sum += sample(src, *t++);
        *dst++ = sum / g.count;
      }
    }
  }
}

}  // namespace edgegrasp::detect
