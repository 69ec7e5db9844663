#pragma once
// The inference backend interface: runs the server's three graphs. Implementations: LibTorch
// (TorchScript) and OpenCV DNN (ONNX). The C++ post-processing between the detector's two graphs
// lives in detect/ and is backend-independent.
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "edgegrasp/server/infer/tensor.hpp"

namespace edgegrasp::server::infer {

enum class Graph {
  kDecoder = 0,   // latent symbols [N, C, h, w] -> RGB [N, 3, h*f, w*f] in [0, 1] (FORMAT.md §2)
  kBackbone = 1,  // detector backbone + RPN (models/detector/README.md)
  kRoiHead = 2,   // detector ROI head
};
inline constexpr std::size_t kGraphCount = 3;
std::string_view to_string(Graph g);

// One graph file and, where the format needs them, its tensor names (ONNX). Empty names mean
// "by position": the graph's inputs and outputs in their declared order.
struct GraphSpec {
  std::string path;
  std::vector<std::string> input_names;
  std::vector<std::string> output_names;
};

class Backend {
 public:
  virtual ~Backend() = default;
  [[nodiscard]] virtual std::string_view name() const = 0;
  [[nodiscard]] virtual bool has(Graph g) const = 0;
  // Runs one graph. Thread-safe. Throws std::runtime_error naming the graph on failure.
  virtual std::vector<Tensor> run(Graph g, std::span<const Tensor> inputs) = 0;
};

struct BackendOptions {
  std::string kind = "torch";     // "torch" (TorchScript files) or "opencv" (ONNX files)
  GraphSpec graphs[kGraphCount];  // empty path: graph not loaded
  int threads = 0;                // intra-op threads; 0 = the library's default
  bool cuda = false;              // LibTorch only, when built with EDGEGRASP_SERVER_CUDA
};

// Throws std::runtime_error for an unknown kind, a backend not built in, or a graph that fails
// to load.
std::unique_ptr<Backend> make_backend(const BackendOptions& options);

std::unique_ptr<Backend> make_opencv_backend(const BackendOptions& options);
std::unique_ptr<Backend> make_torch_backend(const BackendOptions& options);  // if built
[[nodiscard]] bool torch_backend_available();

}  // namespace edgegrasp::server::infer
