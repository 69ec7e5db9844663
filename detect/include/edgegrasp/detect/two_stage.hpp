#pragma once
// The two-stage grasp detector, whatever runs its graphs: backbone+RPN graph -> proposals ->
// ROI Align -> ROI head graph -> grasp decoding. The server runs the graphs on its backends
// (LibTorch, OpenCV DNN; server/infer), the edge's LOCAL scheme on OpenCV DNN (edge_fw/local).
//
// Graph I/O (models/detector, training/detector/export.py):
//   backbone: image [N, 3, H, W] RGB in [0, 1] -> features [N, C, h, w],
//             rpn_logits [N, A, h, w], rpn_deltas [N, 4A, h, w]
//   roi_head: pooled [R, C, roi, roi] -> cls_logits [R, classes], bbox_deltas [R, 4 classes]
#include <vector>

#include "edgegrasp/detect/params.hpp"
#include "edgegrasp/detect/tensor.hpp"
#include "edgegrasp/protocol/grasp.hpp"

namespace edgegrasp::detect {

// The detector's two graphs on some inference library. Each throws std::runtime_error on failure.
class StageGraphs {
 public:
  virtual ~StageGraphs() = default;
  virtual std::vector<Tensor> backbone(const Tensor& images) = 0;
  virtual std::vector<Tensor> roi_head(const Tensor& pooled) = 0;
};

// `images`: float32 RGB NCHW [N, 3, H, W] in [0, 1]. Returns N grasp lists, best first, in input
// pixels; each grasp's object box is the proposal it was refined from, object_id that proposal's
// rank in its image. The ROI head runs once over every image's ROIs. Throws std::runtime_error
// when a graph's outputs have the wrong count or shape.
std::vector<std::vector<protocol::Grasp>> detect_two_stage(StageGraphs& graphs,
                                                           const DetectorParams& params,
                                                           const Tensor& images);

}  // namespace edgegrasp::detect
