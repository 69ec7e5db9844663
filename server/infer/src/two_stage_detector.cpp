#include "edgegrasp/server/infer/two_stage_detector.hpp"

#include <stdexcept>

#include "edgegrasp/detect/two_stage.hpp"

namespace edgegrasp::server::infer {
namespace {

// The detector's graphs on one of the server's backends.
class BackendGraphs final : public detect::StageGraphs {
 public:
  explicit BackendGraphs(Backend& backend) : backend_(backend) {}
  std::vector<Tensor> backbone(const Tensor& images) override {
    return backend_.run(Graph::kBackbone, std::span<const Tensor>(&images, 1));
  }
  std::vector<Tensor> roi_head(const Tensor& pooled) override {
    return backend_.run(Graph::kRoiHead, std::span<const Tensor>(&pooled, 1));
  }

 private:
  Backend& backend_;
};

}  // namespace

TwoStageDetector::TwoStageDetector(Backend& backend, detect::DetectorParams params)
    : backend_(backend), params_(std::move(params)) {
  if (!backend_.has(Graph::kBackbone) || !backend_.has(Graph::kRoiHead)) {
    throw std::runtime_error("detector needs the backbone and ROI head graphs loaded");
  }
}

std::vector<std::vector<protocol::Grasp>> TwoStageDetector::detect(const Tensor& images) {
  BackendGraphs graphs(backend_);
  return detect::detect_two_stage(graphs, params_, images);
}

}  // namespace edgegrasp::server::infer
