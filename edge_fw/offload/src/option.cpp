#include "edgegrasp/edge_fw/offload/option.hpp"

namespace edgegrasp::edge_fw::offload {

std::string_view to_string(Scheme scheme) {
  switch (scheme) {
    case Scheme::kLatent:
      return "LATENT";
    case Scheme::kJpeg:
      return "JPEG";
    case Scheme::kRaw:
      return "RAW";
    case Scheme::kLocal:
      return "LOCAL";
  }
  return "unknown";
}

}  // namespace edgegrasp::edge_fw::offload
