#pragma once
// One ONNX graph on OpenCV DNN (CPU), over detect::Tensor: the one wrapper both the server's
// OpenCV backend (server/infer) and the edge's LOCAL detector (edge_fw/app) run, so neither
// includes the other. Inputs are set by name as headers over the caller's tensors (no copy);
// outputs come back dense, in the order asked for. cv::dnn::Net is not safe to call from two
// threads at once: the caller serialises run() (the server holds a mutex per graph).
#include <opencv2/dnn.hpp>

#include <span>
#include <string>
#include <vector>

#include "edgegrasp/detect/tensor.hpp"

namespace edgegrasp::detect {

class OnnxGraph {
 public:
  /// Loads `path` (throws cv::Exception when OpenCV refuses it). `output_names` empty: the
  /// graph's unconnected outputs, in OpenCV's order.
  OnnxGraph(const std::string& path, std::vector<std::string> input_names,
            std::vector<std::string> output_names);

  /// Runs the graph; input i is fed to input_names[i] (empty name: the graph's only input).
  /// Throws cv::Exception from OpenCV, std::runtime_error when several inputs lack names.
  std::vector<Tensor> run(std::span<const Tensor> inputs);

  const std::vector<std::string>& output_names() const { return output_names_; }

 private:
  cv::dnn::Net net_;
  std::vector<std::string> input_names_;
  std::vector<std::string> output_names_;
};

}  // namespace edgegrasp::detect
