#include "edgegrasp/edge_fw/app/latent_model.hpp"

#include <filesystem>
#include <fstream>
#include <iterator>
#include <vector>

#include "edgegrasp/edge_fw/codec/latent_frame.hpp"
#include "edgegrasp/int8/model/model_loader.hpp"

namespace edgegrasp::edge_fw::app {

std::string latent_model_path(const std::string& models, int point) {
  const std::string egm = models + "/encoder_" + std::to_string(point) + ".egm";
  const std::string egc = models + "/codec_" + std::to_string(point) + ".egc";
  std::error_code ec;
  if (!std::filesystem::exists(egm, ec) && std::filesystem::exists(egc, ec)) return egc;
  return egm;
}

Result<LatentModel> LatentModel::parse(const std::string& path,
                                       std::span<const std::uint8_t> bytes) {
  if (int8::codec::selects_codec_bundle(path, bytes)) {
    auto b = int8::codec::parse_codec_bundle(bytes);
    if (!b) return b.error();
    return LatentModel(std::move(b).value());
  }
  auto m = int8::model::load_model(bytes);
  if (!m) return m.error();
  return LatentModel(std::move(m).value());
}

Result<LatentModel> LatentModel::load(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in.is_open()) return Error{ErrorCode::kUnreadable, path, "cannot be opened"};
  const std::vector<std::uint8_t> bytes{std::istreambuf_iterator<char>(in),
                                        std::istreambuf_iterator<char>()};
  if (in.bad()) return Error{ErrorCode::kUnreadable, path, "cannot be read"};
  return parse(path, bytes);
}

const int8::model::ModelFile& LatentModel::encoder() const noexcept {
  if (const auto* b = bundle()) return b->encoder;
  return std::get<int8::model::ModelFile>(file_);
}

std::uint64_t LatentModel::wire_model_id() const noexcept {
  if (const auto* b = bundle()) return codec::wire_model_id(*b);
  return codec::wire_model_id(std::get<int8::model::ModelFile>(file_));
}

void LatentModel::announce(protocol::Hello& hello) const noexcept {
  if (const auto* b = bundle()) {
    codec::announce_latent(*b, hello);
  } else {
    codec::announce_latent(std::get<int8::model::ModelFile>(file_), hello);
  }
}

Result<std::unique_ptr<FrameEncoder>> LatentModel::make_encoder(std::string name,
                                                                std::int32_t height,
                                                                std::int32_t width,
                                                                std::uint32_t threads) const {
  if (const auto* b = bundle()) {
    return make_latent_encoder_v2(*b, std::move(name), height, width, threads);
  }
  return make_latent_encoder(std::get<int8::model::ModelFile>(file_), std::move(name), height,
                             width, threads);
}

}  // namespace edgegrasp::edge_fw::app
