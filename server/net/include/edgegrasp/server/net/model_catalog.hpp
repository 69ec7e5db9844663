#pragma once
// The codec models this server holds, by model id (HELLO.model_id: a v1 model file's id,
// models/FORMAT.md §4, or a v2 bundle's, §5). HELLO is checked the same way for both.
#include <cstdint>
#include <map>
#include <optional>
#include <string>

namespace edgegrasp::server::net {

struct ModelInfo {
  std::uint16_t latent_channels = 0;
  std::uint16_t downsample = 0;
  std::uint8_t codec_version = 1;  // 1 or 2: the LATENT layout its robots send (SPEC.md §5.3)
};

class ModelCatalog {
 public:
  void add(std::uint64_t model_id, ModelInfo info) { models_[model_id] = info; }
  [[nodiscard]] std::optional<ModelInfo> find(std::uint64_t model_id) const {
    const auto it = models_.find(model_id);
    if (it == models_.end()) return std::nullopt;
    return it->second;
  }
  [[nodiscard]] bool empty() const { return models_.empty(); }
  // "0x0123456789abcdef (v1), ..." for refusal reasons and logs.
  [[nodiscard]] std::string describe() const;

 private:
  std::map<std::uint64_t, ModelInfo> models_;
};

}  // namespace edgegrasp::server::net
