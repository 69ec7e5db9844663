#pragma once
// The LATENT scheme's model as the edge is configured with it: a codec v1 encoder file (`.egm`,
// models/FORMAT.md section 4) or a codec v2 bundle (`.egc`, section 5). A path ending `.egc`, or a
// file whose magic is "EGCODEC\0", selects v2 (int8::codec::selects_codec_bundle); anything else is
// read as an encoder file. HELLO then names the file's id (the bundle's for v2), and the server
// picks the stream layout by it.
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <variant>

#include "edgegrasp/edge_fw/app/frame_encoder.hpp"
#include "edgegrasp/edge_fw/result.hpp"
#include "edgegrasp/int8/codec/codec_bundle.hpp"
#include "edgegrasp/int8/model/model_file.hpp"
#include "edgegrasp/protocol/messages.hpp"

namespace edgegrasp::edge_fw::app {

// The model file of operating point `point` in the folder `models`: encoder_<point>.egm (a v1
// folder, models/codec), else codec_<point>.egc where that exists (a v2 folder, models/codec_v2);
// the .egm path when neither does (its load then says it cannot be opened).
std::string latent_model_path(const std::string& models, int point);

class LatentModel {
 public:
  // The file at `path`: kUnreadable (where = the path) if it cannot be read, else what
  // parse_codec_bundle (v2) or int8::model::load_model (v1) refuses.
  static Result<LatentModel> load(const std::string& path);
  // The same from bytes already read (`path` only selects by its ending).
  static Result<LatentModel> parse(const std::string& path, std::span<const std::uint8_t> bytes);

  bool is_v2() const noexcept { return std::holds_alternative<int8::codec::CodecBundle>(file_); }
  // The image encoder (a v1 file itself, a bundle's embedded encoder).
  const int8::model::ModelFile& encoder() const noexcept;
  // The bundle when is_v2(), else null.
  const int8::codec::CodecBundle* bundle() const noexcept {
    return std::get_if<int8::codec::CodecBundle>(&file_);
  }
  // HELLO's model_id: the file's (v1) or the bundle's (v2) id.
  std::uint64_t wire_model_id() const noexcept;
  // What HELLO says about LATENT (codec::announce_latent for the file).
  void announce(protocol::Hello& hello) const noexcept;
  // The LATENT FrameEncoder of this codec (make_latent_encoder or make_latent_encoder_v2); this
  // LatentModel must outlive it.
  Result<std::unique_ptr<FrameEncoder>> make_encoder(std::string name, std::int32_t height,
                                                     std::int32_t width,
                                                     std::uint32_t threads) const;

 private:
  explicit LatentModel(std::variant<int8::model::ModelFile, int8::codec::CodecBundle> f)
      : file_(std::move(f)) {}
  std::variant<int8::model::ModelFile, int8::codec::CodecBundle> file_;
};

}  // namespace edgegrasp::edge_fw::app
