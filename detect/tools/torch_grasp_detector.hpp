#pragma once
// The two exported TorchScript graphs (models/detector/backbone_rpn.pt, roi_head.pt) joined by
// edgegrasp::detect's post-processing: image -> proposals -> ROI Align -> grasps.
#include <filesystem>
#include <memory>
#include <vector>

#include "edgegrasp/detect/grasp.hpp"
#include "edgegrasp/detect/params.hpp"
#include "edgegrasp/detect/proposals.hpp"

namespace edgegrasp::detect::tools {

struct DetectionTrace {
  std::vector<Proposal> proposals;
  std::vector<Grasp> grasps;
};

class TorchGraspDetector {
 public:
  // Loads backbone_rpn.pt, roi_head.pt and detector.cfg from model_dir; throws with the path on
  // a missing or unreadable file.
  explicit TorchGraspDetector(const std::filesystem::path& model_dir);
  ~TorchGraspDetector();
  TorchGraspDetector(const TorchGraspDetector&) = delete;
  TorchGraspDetector& operator=(const TorchGraspDetector&) = delete;

  // image: 3 * height * width floats, RGB planes in [0, 1].
  DetectionTrace detect(const std::vector<float>& image, int height, int width);
  const DetectorParams& params() const { return params_; }

 private:
  struct Graphs;
  std::unique_ptr<Graphs> graphs_;
  DetectorParams params_;
};

}  // namespace edgegrasp::detect::tools
