#include "edgegrasp/detect/onnx_graph.hpp"

#include <opencv2/core.hpp>

#include <stdexcept>

namespace edgegrasp::detect {

OnnxGraph::OnnxGraph(const std::string& path, std::vector<std::string> input_names,
                     std::vector<std::string> output_names)
    : net_(cv::dnn::readNetFromONNX(path)),
      input_names_(std::move(input_names)),
      output_names_(std::move(output_names)) {
  net_.setPreferableBackend(cv::dnn::DNN_BACKEND_OPENCV);
  net_.setPreferableTarget(cv::dnn::DNN_TARGET_CPU);
  if (output_names_.empty()) output_names_ = net_.getUnconnectedOutLayersNames();
}

std::vector<Tensor> OnnxGraph::run(std::span<const Tensor> inputs) {
  std::vector<cv::Mat> blobs;  // headers over the caller's data: setInput copies nothing
  blobs.reserve(inputs.size());
  for (std::size_t i = 0; i < inputs.size(); ++i) {
    std::vector<int> dims(inputs[i].shape.begin(), inputs[i].shape.end());
    blobs.emplace_back(static_cast<int>(dims.size()), dims.data(), CV_32F,
                       const_cast<float*>(inputs[i].data.data()));
    const std::string input_name = i < input_names_.size() ? input_names_[i] : std::string();
    if (input_name.empty() && inputs.size() > 1) {
      throw std::runtime_error("graph has several inputs: names are required");
    }
    net_.setInput(blobs.back(), input_name);
  }
  std::vector<cv::Mat> outs;
  net_.forward(outs, output_names_);
  std::vector<Tensor> result;
  result.reserve(outs.size());
  for (auto& m : outs) {
    Tensor t;
    for (int d = 0; d < m.dims; ++d) t.shape.push_back(m.size[d]);
    const cv::Mat dense = m.isContinuous() ? m : m.clone();
    const auto* p = dense.ptr<float>();
    t.data.assign(p, p + dense.total());
    result.push_back(std::move(t));
  }
  return result;
}

}  // namespace edgegrasp::detect
