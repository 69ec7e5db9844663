// OpenCV DNN over ONNX. cv::dnn::Net is not safe to call from two threads at once, so each graph
// has its own mutex (graphs run concurrently with each other, not with themselves).
#include <opencv2/core.hpp>
#include <opencv2/dnn.hpp>

#include <array>
#include <mutex>
#include <optional>
#include <stdexcept>

#include "edgegrasp/detect/onnx_graph.hpp"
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
        slot.net.emplace(spec.path, spec.input_names, spec.output_names);
      } catch (const cv::Exception& e) {
        throw std::runtime_error("opencv: cannot load " + std::string(to_string(Graph(i))) + " '" +
                                 spec.path + "': " + e.what());
      }
      slot.spec = spec;
      slot.spec.output_names = slot.net->output_names();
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
      return slot.net->run(inputs);  // detect's one OpenCV DNN wrapper (onnx_graph.hpp)
    } catch (const cv::Exception& e) {
      throw std::runtime_error("opencv: " + std::string(to_string(g)) + ": " + e.what());
    }
  }

  struct Slot {
    std::optional<detect::OnnxGraph> net;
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
