// Stands in for torch_backend.cpp when LibTorch was not found at build time.
#include <stdexcept>

#include "edgegrasp/server/infer/backend.hpp"

namespace edgegrasp::server::infer {

std::unique_ptr<Backend> make_torch_backend(const BackendOptions&) {
  throw std::runtime_error("backend 'torch' not built in (LibTorch not found at build time)");
}
bool torch_backend_available() {
  return false;
}

}  // namespace edgegrasp::server::infer
