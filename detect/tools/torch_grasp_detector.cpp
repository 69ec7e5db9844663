#include "torch_grasp_detector.hpp"

#include <torch/script.h>

#include <stdexcept>

#include "edgegrasp/detect/grasp_decoder.hpp"
#include "edgegrasp/detect/roi_align.hpp"

namespace edgegrasp::detect::tools {

struct TorchGraspDetector::Graphs {
  torch::jit::script::Module backbone_rpn;
  torch::jit::script::Module roi_head;
};

namespace {

torch::jit::script::Module load_graph(const std::filesystem::path& path) {
  if (!std::filesystem::exists(path))
    throw std::runtime_error("model file not found: " + path.string());
  try {
    auto m = torch::jit::load(path.string());
    m.eval();
    return m;
  } catch (const c10::Error& e) {
    throw std::runtime_error("cannot load TorchScript " + path.string() + ": " +
                             e.what_without_backtrace());
  }
}

std::span<const float> span_of(const torch::Tensor& t) {
  return {t.data_ptr<float>(), static_cast<std::size_t>(t.numel())};
}

}  // namespace

TorchGraspDetector::TorchGraspDetector(const std::filesystem::path& model_dir)
    : graphs_(std::make_unique<Graphs>()), params_(load_params(model_dir / "detector.cfg")) {
  graphs_->backbone_rpn = load_graph(model_dir / "backbone_rpn.pt");
  graphs_->roi_head = load_graph(model_dir / "roi_head.pt");
}

TorchGraspDetector::~TorchGraspDetector() = default;

DetectionTrace TorchGraspDetector::detect(const std::vector<float>& image, int height, int width) {
  if (image.size() != 3U * static_cast<std::size_t>(height) * static_cast<std::size_t>(width)) {
    throw std::invalid_argument("detect: image buffer does not match its size");
  }
  torch::NoGradGuard no_grad;
  auto input =
      torch::from_blob(const_cast<float*>(image.data()), {1, 3, height, width}, torch::kFloat32);
  auto outputs = graphs_->backbone_rpn.forward({input}).toTuple();
  const torch::Tensor features = outputs->elements()[0].toTensor().contiguous();
  const torch::Tensor logits = outputs->elements()[1].toTensor().contiguous();
  const torch::Tensor deltas = outputs->elements()[2].toTensor().contiguous();
  const auto feat_h = static_cast<int>(features.size(2));
  const auto feat_w = static_cast<int>(features.size(3));
  const auto channels = static_cast<int>(features.size(1));
  DetectionTrace trace;
  trace.proposals =
      make_proposals(params_, span_of(logits), span_of(deltas), feat_h, feat_w, height, width);
  if (trace.proposals.empty()) return trace;
  std::vector<Box> rois;
  rois.reserve(trace.proposals.size());
  for (const Proposal& p : trace.proposals) rois.push_back(p.box);
  auto pooled = torch::empty(
      {static_cast<std::int64_t>(rois.size()), channels, params_.roi_size, params_.roi_size},
      torch::kFloat32);
  roi_align(params_, {span_of(features), channels, feat_h, feat_w}, rois,
            {pooled.data_ptr<float>(), static_cast<std::size_t>(pooled.numel())});
  auto head = graphs_->roi_head.forward({pooled}).toTuple();
  const torch::Tensor cls = head->elements()[0].toTensor().contiguous();
  const torch::Tensor box = head->elements()[1].toTensor().contiguous();
  trace.grasps = decode_grasps(params_, trace.proposals, span_of(cls), span_of(box), height, width);
  return trace;
}

}  // namespace edgegrasp::detect::tools
