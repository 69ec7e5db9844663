#include "edgegrasp/server/detect/roi_align.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <vector>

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

// Where one ROI's bins sample the map: per bin and sample, the four neighbours and their
// bilinear weights (zero weights outside the map), as bilinear() computes them.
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

}  // namespace

void roi_align_reference(const DetectorParams& p, const FeatureMap& f, std::span<const Box> rois,
                         std::span<float> out) {
  check_sizes(p, f, rois.size(), out);
  const auto plane = static_cast<std::size_t>(f.height) * static_cast<std::size_t>(f.width);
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

// The same arithmetic as roi_align_reference (bit-identical: the same weights, the same order of
// additions), with each ROI's sampling taps computed once for all channels instead of per channel.
void roi_align(const DetectorParams& p, const FeatureMap& f, std::span<const Box> rois,
               std::span<float> out) {
  check_sizes(p, f, rois.size(), out);
  const auto plane = static_cast<std::size_t>(f.height) * static_cast<std::size_t>(f.width);
  const int pooled = p.roi_size;
  const float scale = 1.0F / static_cast<float>(p.feature_stride);
  const float offset = p.roi_aligned ? 0.5F : 0.0F;
  std::vector<Tap> taps;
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
    const auto per_bin = static_cast<std::size_t>(std::max(grid_h, 0) * std::max(grid_w, 0));
    taps.clear();
    for (int out_y = 0; out_y < pooled; ++out_y) {
      for (int out_x = 0; out_x < pooled; ++out_x) {
        for (int iy = 0; iy < grid_h; ++iy) {
          const float y = start_y + static_cast<float>(out_y) * bin_h +
                          (static_cast<float>(iy) + 0.5F) * bin_h / static_cast<float>(grid_h);
          for (int ix = 0; ix < grid_w; ++ix) {
            const float x = start_x + static_cast<float>(out_x) * bin_w +
                            (static_cast<float>(ix) + 0.5F) * bin_w / static_cast<float>(grid_w);
            taps.push_back(make_tap(f.height, f.width, y, x));
          }
        }
      }
    }
    const auto bins = static_cast<std::size_t>(pooled) * static_cast<std::size_t>(pooled);
    for (int ch = 0; ch < f.channels; ++ch) {
      const float* src = f.data.data() + static_cast<std::size_t>(ch) * plane;
      const Tap* t = taps.data();
      for (std::size_t b = 0; b < bins; ++b) {
        float sum = 0.0F;
        for (std::size_t k = 0; k < per_bin; ++k, ++t) {
          sum += t->w00 * src[t->i00] + t->w01 * src[t->i01] + t->w10 * src[t->i10] +
                 t->w11 * src[t->i11];
        }
        *dst++ = sum / count;
      }
    }
  }
}

}  // namespace edgegrasp::server::detect
