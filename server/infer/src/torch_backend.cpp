// LibTorch over TorchScript. The only translation unit that includes the LibTorch headers (they
// cost tens of seconds per file). A TorchScript module's forward is safe to call concurrently.
#include <ATen/Parallel.h>
#include <torch/script.h>

#include <array>
#include <optional>
#include <stdexcept>

#include "edgegrasp/server/infer/backend.hpp"

namespace edgegrasp::server::infer {
namespace {

void flatten(const c10::IValue& v, std::vector<at::Tensor>& out) {
  if (v.isTensor()) {
    out.push_back(v.toTensor());
  } else if (v.isTuple()) {
    for (const auto& e : v.toTupleRef().elements()) flatten(e, out);
  } else if (v.isList()) {
    for (const auto& e : v.toListRef()) flatten(e, out);
  } else if (v.isTensorList()) {
    for (const auto& t : v.toTensorVector()) out.push_back(t);
  } else {
    throw std::runtime_error("unsupported TorchScript output type " + v.tagKind());
  }
}

class TorchBackend final : public Backend {
 public:
  explicit TorchBackend(const BackendOptions& options)
      : device_(options.cuda ? torch::kCUDA : torch::kCPU) {
#ifndef EDGEGRASP_TORCH_CUDA
    if (options.cuda) throw std::runtime_error("torch: built without the CUDA path");
#else
    if (options.cuda && !torch::cuda::is_available()) {
      throw std::runtime_error("torch: CUDA requested but no CUDA device is available");
    }
#endif
    if (options.threads > 0) {
      at::set_num_threads(options.threads);
    }
    for (std::size_t i = 0; i < kGraphCount; ++i) {
      const auto& spec = options.graphs[i];
      if (spec.path.empty()) continue;
      try {
        auto module = torch::jit::load(spec.path, device_);
        module.eval();
        graphs_[i].emplace(std::move(module));
      } catch (const c10::Error& e) {
        throw std::runtime_error("torch: cannot load " + std::string(to_string(Graph(i))) + " '" +
                                 spec.path + "': " + e.what_without_backtrace());
      }
    }
  }

  std::string_view name() const override {
    return "torch";
  }
  bool has(Graph g) const override {
    return graphs_[static_cast<std::size_t>(g)].has_value();
  }

  std::vector<Tensor> run(Graph g, std::span<const Tensor> inputs) override {
    auto& module = graphs_[static_cast<std::size_t>(g)];
    if (!module)
      throw std::runtime_error("torch: graph " + std::string(to_string(g)) + " not loaded");
    try {
      const c10::InferenceMode guard;
      std::vector<c10::IValue> args;
      args.reserve(inputs.size());
      for (const auto& in : inputs) {
        // from_blob borrows the caller's buffer for the call; forward does not write inputs.
        auto t = torch::from_blob(const_cast<float*>(in.data.data()), in.shape, torch::kFloat32);
        args.emplace_back(device_.is_cpu() ? t : t.to(device_));
      }
      std::vector<at::Tensor> outs;
      flatten(module->forward(args), outs);
      std::vector<Tensor> result;
      result.reserve(outs.size());
      for (auto& o : outs) {
        const auto c = o.to(torch::kCPU, torch::kFloat32).contiguous();
        Tensor t;
        t.shape.assign(c.sizes().begin(), c.sizes().end());
        const auto* p = c.data_ptr<float>();
        t.data.assign(p, p + c.numel());
        result.push_back(std::move(t));
      }
      return result;
    } catch (const c10::Error& e) {
      throw std::runtime_error("torch: " + std::string(to_string(g)) + ": " +
                               e.what_without_backtrace());
    }
  }

 private:
  torch::Device device_;
  std::array<std::optional<torch::jit::script::Module>, kGraphCount> graphs_;
};

}  // namespace

std::unique_ptr<Backend> make_torch_backend(const BackendOptions& options) {
  return std::make_unique<TorchBackend>(options);
}
bool torch_backend_available() {
  return true;
}

}  // namespace edgegrasp::server::infer
