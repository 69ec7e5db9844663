#pragma once
// ROI Align with torchvision.ops.roi_align's semantics (output roi_size x roi_size, spatial
// scale 1 / feature_stride, sampling_ratio samples per bin side, `aligned` half-pixel offset).
#include <span>

#include "edgegrasp/detect/box.hpp"
#include "edgegrasp/detect/params.hpp"

namespace edgegrasp::detect {

struct FeatureMap {
  std::span<const float> data;  // [channels, height, width]
  int channels, height, width;
};

// Floats the output needs: rois * channels * roi_size^2 (the caller owns the buffer).
std::size_t roi_align_output_size(const DetectorParams& p, std::size_t rois, int channels);
// out: [rois, channels, roi_size, roi_size]. Throws std::invalid_argument on size mismatches.
// roi_align computes each ROI's sampling taps once for all channels; roi_align_reference is the
// plain per-channel loop it is tested against (bit-identical results).
void roi_align(const DetectorParams& p, const FeatureMap& features, std::span<const Box> rois,
               std::span<float> out);
void roi_align_reference(const DetectorParams& p, const FeatureMap& features,
                         std::span<const Box> rois, std::span<float> out);

}  // namespace edgegrasp::detect
