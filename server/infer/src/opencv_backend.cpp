// OpenCV DNN over ONNX. cv::dnn::Net is not safe to call from two threads at once, so each graph
// has its own mutex (graphs run concurrently with each other, not with themselves).
#include <opencv2/core.hpp>
#include <opencv2/dnn.hpp>

#include <array>
#include <mutex>
#include <optional>
#include <stdexcept>

#include "edgegrasp/server/infer/backend.hpp"

namespace edgegrasp::server::infer {
namespace {

class OpenCvBackend final : public Backend {
 public:
  explicit OpenCvBackend(const BackendOptions& options) {
    if (options.threads > 0) cv::setNumThreads(options.threads);
    for (std::size_t i = 0; i < kGraphCount; ++i) {
      const auto& spec = options.graphs[i];
      if (spec.path.empty()) continue;
      auto& slot = graphs_[i];
      try {
        slot.net = cv::dnn::readNetFromONNX(spec.path);
      } catch (const cv::Exception& e) {
        throw std::runtime_error("opencv: cannot load " + std::string(to_string(Graph(i))) + " '" +
                                 spec.path + "': " + e.what());
      }
      slot.net->setPreferableBackend(cv::dnn::DNN_BACKEND_OPENCV);
      slot.net->setPreferableTarget(cv::dnn::DNN_TARGET_CPU);
      slot.spec = spec;
      if (slot.spec.output_names.empty()) {
        slot.spec.output_names = slot.net->getUnconnectedOutLayersNames();
      }
    }
  }

  std::string_view name() const override { return "opencv"; }
  bool has(Graph g) const override { return graphs_[static_cast<std::size_t>(g)].net.has_value(); }

  std::vector<Tensor> run(Graph g, std::span<const Tensor> inputs) override {
    auto& slot = graphs_[static_cast<std::size_t>(g)];
    if (!slot.net)
      throw std::runtime_error("opencv: graph " + std::string(to_string(g)) + " not loaded");
    const std::lock_guard lock(slot.mutex);
    const bool batched =
        inputs.size() == 1 && inputs[0].shape.size() >= 1 && inputs[0].shape[0] > 1;
    if (batched && !slot.per_sample) {
      try {
        auto out = run_locked(slot, g, inputs);
        if (!out.empty() && !out[0].shape.empty() && out[0].shape[0] == inputs[0].shape[0]) {
          return out;
        }
      } catch (const std::runtime_error&) {
      }
      // ONNX files exported with a fixed batch of 1 (the shipped ones): run sample by sample
      // from now on. Every graph here treats the samples of dim 0 independently.
      slot.per_sample = true;
    }
    if (!batched) return run_locked(slot, g, inputs);
    const auto n = inputs[0].shape[0];
    const auto per = inputs[0].size() / static_cast<std::size_t>(n);
    std::vector<Tensor> joined;
    for (std::int64_t i = 0; i < n; ++i) {
      Tensor one;
      one.shape = inputs[0].shape;
      one.shape[0] = 1;
      const auto begin = inputs[0].data.begin() + static_cast<std::ptrdiff_t>(per) * i;
      one.data.assign(begin, begin + static_cast<std::ptrdiff_t>(per));
      auto out = run_locked(slot, g, std::span<const Tensor>(&one, 1));
      if (joined.empty()) {
        joined = std::move(out);
        for (auto& t : joined) t.data.reserve(t.size() * static_cast<std::size_t>(n));
        continue;
      }
      for (std::size_t k = 0; k < out.size(); ++k) {
        joined[k].shape[0] += out[k].shape[0];
        joined[k].data.insert(joined[k].data.end(), out[k].data.begin(), out[k].data.end());
      }
    }
    return joined;
  }

 private:
  struct Slot;
  static std::vector<Tensor> run_locked(Slot& slot, Graph g, std::span<const Tensor> inputs) {
    try {
      std::vector<cv::Mat> blobs;  // headers over the caller's data: setInput copies nothing
      blobs.reserve(inputs.size());
      for (std::size_t i = 0; i < inputs.size(); ++i) {
        std::vector<int> dims(inputs[i].shape.begin(), inputs[i].shape.end());
        blobs.emplace_back(static_cast<int>(dims.size()), dims.data(), CV_32F,
                           const_cast<float*>(inputs[i].data.data()));
        const std::string input_name =
            i < slot.spec.input_names.size() ? slot.spec.input_names[i] : std::string();
        if (input_name.empty() && inputs.size() > 1) {
          throw std::runtime_error("graph has several inputs: names are required");
        }
        slot.net->setInput(blobs.back(), input_name);
      }
      std::vector<cv::Mat> outs;
      slot.net->forward(outs, slot.spec.output_names);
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
    } catch (const cv::Exception& e) {
      throw std::runtime_error("opencv: " + std::string(to_string(g)) + ": " + e.what());
    }
  }

  struct Slot {
    std::optional<cv::dnn::Net> net;
    GraphSpec spec;
    std::mutex mutex;
    bool per_sample = false;  // the graph refused a batch > 1
  };
  std::array<Slot, kGraphCount> graphs_;
};

}  // namespace

std::unique_ptr<Backend> make_opencv_backend(const BackendOptions& options) {
  return std::make_unique<OpenCvBackend>(options);
}

}  // namespace edgegrasp::server::infer
