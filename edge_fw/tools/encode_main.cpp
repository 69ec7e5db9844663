// edgegrasp-encode: one image → the latent bitstream, with the edge firmware's own loader,
// kernels and rANS coder. Usage:
//   edgegrasp-encode MODEL.egm IMAGE.ppm OUT.rans
//   edgegrasp-encode MODEL.egm IMAGE.rgb OUT.rans --raw HEIGHT WIDTH
// Prints the latent shape, the byte count and the Isa used on stderr. Exit 0 on success, 1 on a
// usage error, 2 on bad input (the message names what was wrong).
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "edgegrasp/edge_fw/codec/latent_coder.hpp"
#include "edgegrasp/edge_fw/model/encoder.hpp"
#include "edgegrasp/edge_fw/model/image_file.hpp"
#include "edgegrasp/edge_fw/model/model_loader.hpp"

namespace {

bool read_all(const char* path, std::vector<std::uint8_t>& out) {
  std::ifstream f(path, std::ios::binary);
  if (!f) return false;
  out.assign(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
  return true;
}

int usage() {
  std::fputs(
      "usage: edgegrasp-encode MODEL.egm IMAGE.ppm OUT.rans\n"
      "       edgegrasp-encode MODEL.egm IMAGE.rgb OUT.rans --raw HEIGHT WIDTH\n",
      stderr);
  return 1;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace edgegrasp::edge_fw;
  if (argc != 4 && argc != 7) return usage();
  std::vector<std::uint8_t> model_bytes, image_bytes;
  if (!read_all(argv[1], model_bytes)) {
    std::fprintf(stderr, "cannot read model %s\n", argv[1]);
    return 2;
  }
  const model::LoadResult loaded = model::load_model(model_bytes);
  if (!loaded.model) {
    std::fprintf(stderr, "model %s refused: %s\n", argv[1], loaded.describe().c_str());
    return 2;
  }
  if (!read_all(argv[2], image_bytes)) {
    std::fprintf(stderr, "cannot read image %s\n", argv[2]);
    return 2;
  }
  model::RgbImage img;
  if (argc == 7) {
    if (std::string(argv[4]) != "--raw") return usage();
    img.height = std::atoi(argv[5]);
    img.width = std::atoi(argv[6]);
    if (img.height < 1 || img.width < 1 || img.height > 8192 || img.width > 8192 ||
        image_bytes.size() !=
            static_cast<std::size_t>(img.height) * static_cast<std::size_t>(img.width) * 3) {
      std::fprintf(stderr, "raw image %s is not %s x %s x 3 bytes\n", argv[2], argv[5], argv[6]);
      return 2;
    }
    img.pixels = std::move(image_bytes);
  } else {
    std::string err;
    auto ppm = model::parse_ppm(image_bytes, &err);
    if (!ppm) {
      std::fprintf(stderr, "image %s refused: %s\n", argv[2], err.c_str());
      return 2;
    }
    img = std::move(*ppm);
  }
  std::string err;
  auto enc =
      model::Encoder::create(*loaded.model, img.height, img.width, kernels::best_isa(), &err);
  if (!enc) {
    std::fprintf(stderr, "cannot plan the encoder: %s\n", err.c_str());
    return 2;
  }
  const auto latent = enc->encode(img.pixels);
  std::vector<std::uint8_t> stream(codec::max_bitstream_bytes(latent.size()));
  const auto r = codec::encode_latent(latent, loaded.model->tables, stream);
  if (r.error != edgegrasp::entropy::Error::kOk) {
    std::fprintf(stderr, "entropy coding failed: %s\n",
                 std::string(edgegrasp::entropy::to_string(r.error)).c_str());
    return 2;
  }
  std::ofstream out(argv[3], std::ios::binary);
  out.write(reinterpret_cast<const char*>(stream.data()), static_cast<std::streamsize>(r.bytes));
  if (!out) {
    std::fprintf(stderr, "cannot write %s\n", argv[3]);
    return 2;
  }
  const auto s = enc->latent_shape();
  std::fprintf(stderr, "%dx%d -> latent %dx%dx%d -> %zu bytes (%s, arena %zu B, weights %zu B)\n",
               img.height, img.width, s.h, s.w, s.c, r.bytes,
               std::string(kernels::isa_name(enc->isa())).c_str(), enc->arena_bytes(),
               enc->packed_weight_bytes());
  return 0;
}
