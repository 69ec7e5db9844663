#pragma once
// Image batch -> grasps. The two-stage detector (backbone+RPN graph, detect/'s proposals
// and ROI Align, ROI head graph, grasp decoding) implements it; tests may use simpler ones.
#include <vector>

#include "edgegrasp/protocol/grasp.hpp"
#include "edgegrasp/server/infer/tensor.hpp"

namespace edgegrasp::server::infer {

class GraspDetector {
 public:
  virtual ~GraspDetector() = default;
  // `images`: float32 RGB NCHW [N, 3, H, W] in [0, 1]. Returns N grasp lists, best first, in
  // input pixels. Thread-safe. Throws std::runtime_error on failure.
  virtual std::vector<std::vector<protocol::Grasp>> detect(const Tensor& images) = 0;
};

}  // namespace edgegrasp::server::infer
