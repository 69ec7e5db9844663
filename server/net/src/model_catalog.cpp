#include "edgegrasp/server/net/model_catalog.hpp"

#include <fmt/format.h>

namespace edgegrasp::server::net {

std::string ModelCatalog::describe() const {
  std::string out;
  for (const auto& [id, info] : models_) {
    if (!out.empty()) out += ", ";
    out += fmt::format("{:#018x} (v{})", id, info.codec_version);
  }
  return out.empty() ? "none" : out;
}

}  // namespace edgegrasp::server::net
