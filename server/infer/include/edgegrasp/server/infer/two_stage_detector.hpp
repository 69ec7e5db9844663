#pragma once
// The grasp detector of models/detector: backbone+RPN graph -> proposals (server/detect) ->
// ROI Align (server/detect) -> ROI head graph -> grasp decoding (server/detect), on any Backend.
//
// Graph I/O (models/detector, training/detector/export.py):
//   backbone: image [N, 3, H, W] RGB in [0, 1] -> features [N, C, h, w],
//             rpn_logits [N, A, h, w], rpn_deltas [N, 4A, h, w]
//   roi_head: pooled [R, C, roi, roi] -> cls_logits [R, classes], bbox_deltas [R, 4 classes]
#include "edgegrasp/server/detect/params.hpp"
#include "edgegrasp/server/infer/backend.hpp"
#include "edgegrasp/server/infer/grasp_detector.hpp"

namespace edgegrasp::server::infer {

class TwoStageDetector final : public GraspDetector {
 public:
  // `backend` must hold kBackbone and kRoiHead and outlive the detector.
  TwoStageDetector(Backend& backend, detect::DetectorParams params);
  std::vector<std::vector<protocol::Grasp>> detect(const Tensor& images) override;

 private:
  Backend& backend_;
  detect::DetectorParams params_;
};

}  // namespace edgegrasp::server::infer
