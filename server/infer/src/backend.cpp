#include "edgegrasp/server/infer/backend.hpp"

#include <stdexcept>

namespace edgegrasp::server::infer {

std::string_view to_string(Graph g) {
  switch (g) {
    case Graph::kDecoder:
      return "decoder";
    case Graph::kBackbone:
      return "backbone";
    case Graph::kRoiHead:
      return "roi_head";
  }
  return "?";
}

std::unique_ptr<Backend> make_backend(const BackendOptions& options) {
  if (options.kind == "opencv") return make_opencv_backend(options);
  if (options.kind == "torch") {
    if (!torch_backend_available()) {
      throw std::runtime_error("backend 'torch' not built in (LibTorch not found at build time)");
    }
    return make_torch_backend(options);
  }
  throw std::runtime_error("unknown backend '" + options.kind + "' (torch or opencv)");
}

}  // namespace edgegrasp::server::infer
