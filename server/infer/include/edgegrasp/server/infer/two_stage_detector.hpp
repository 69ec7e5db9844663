#pragma once
// The grasp detector of models/detector on one of the server's backends: detect/two_stage.hpp
// (the graphs' I/O and the C++ half between them) with both graphs run by `backend`.
#include "edgegrasp/detect/params.hpp"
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
