// edgegrasp-encode: one image → the latent bitstream, with the edge firmware's own loader,
// kernels and rANS coder. Usage:
//   edgegrasp-encode MODEL.egm IMAGE.ppm OUT.rans
//   edgegrasp-encode MODEL.egm IMAGE.rgb OUT.rans --raw HEIGHT WIDTH
// either with --threads N (1..64, default 1): the encoder's worker threads (same bytes for any N).
// MODEL may be a codec v2 bundle (CODEC.egc, or any file with the bundle magic): OUT is then the
// whole v2 FRAME data (models/FORMAT.md section 5: the header, ẑ's stream, y's stream), exactly
// what the edge sends.
// Prints the latent shape, the byte count and the Isa used on stderr. Exit 0 on success, 1 on a
// usage error, 2 on bad input (the message names what was wrong).
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "edgegrasp/edge_fw/codec/latent_coder.hpp"
#include "edgegrasp/edge_fw/codec/latent_encoder_v2.hpp"
#include "edgegrasp/edge_fw/io/ppm_file.hpp"
#include "edgegrasp/int8/codec/codec_bundle.hpp"
#include "edgegrasp/int8/model/encoder.hpp"
#include "edgegrasp/int8/model/model_loader.hpp"

namespace {

bool read_all(const char* path, std::vector<std::uint8_t>& out) {
  std::ifstream f(path, std::ios::binary);
  if (!f) return false;
  out.assign(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
  return true;
}

// Writes `data` to `path`; false (and says so) if it cannot.
bool write_all(const char* path, std::span<const std::uint8_t> data) {
  std::ofstream out(path, std::ios::binary);
  out.write(reinterpret_cast<const char*>(data.data()), static_cast<std::streamsize>(data.size()));
  if (!out) {
    std::fprintf(stderr, "cannot write %s\n", path);
    return false;
  }
  return true;
}

int usage() {
  std::fputs(
      "usage: edgegrasp-encode MODEL.egm IMAGE.ppm OUT.rans [--threads N]\n"
      "       edgegrasp-encode MODEL.egm IMAGE.rgb OUT.rans --raw HEIGHT WIDTH [--threads N]\n"
      "       (MODEL may be a codec v2 bundle, CODEC.egc: OUT is the whole v2 FRAME data)\n",
      stderr);
  return 1;
}

// A whole decimal integer in [lo, hi], else false.
bool parse_int(const char* s, long lo, long hi, long& out) {
  errno = 0;
  char* end = nullptr;
  const long v = std::strtol(s, &end, 10);
  if (errno != 0 || end == s || *end != '\0' || v < lo || v > hi) return false;
  out = v;
  return true;
}

struct Options {
  const char* raw_h = nullptr;
  const char* raw_w = nullptr;
  long threads = 1;
};

// The flags after the three paths; false on anything unknown or malformed.
bool parse_options(int argc, char** argv, Options& o) {
  for (int i = 4; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--raw" && i + 2 < argc && o.raw_h == nullptr) {
      o.raw_h = argv[++i];
      o.raw_w = argv[++i];
    } else if (a == "--threads" && i + 1 < argc) {
      if (!parse_int(argv[++i], 1, edgegrasp::int8::model::Encoder::kMaxThreads, o.threads)) {
        std::fprintf(stderr, "--threads %s: not an integer in 1..%u\n", argv[i],
                     edgegrasp::int8::model::Encoder::kMaxThreads);
        return false;
      }
    } else {
      return false;
    }
  }
  return true;
}

// The image at `path`: a PPM, or with --raw HEIGHT WIDTH bare RGB bytes; false (and says why)
// if it cannot be read or is not what it should be.
bool read_image(const char* path, const Options& opt, edgegrasp::edge_fw::io::RgbImage& img) {
  std::vector<std::uint8_t> bytes;
  if (!read_all(path, bytes)) {
    std::fprintf(stderr, "cannot read image %s\n", path);
    return false;
  }
  if (opt.raw_h != nullptr) {
    long h = 0, w = 0;
    if (!parse_int(opt.raw_h, 1, 8192, h) || !parse_int(opt.raw_w, 1, 8192, w) ||
        bytes.size() != static_cast<std::size_t>(h) * static_cast<std::size_t>(w) * 3) {
      std::fprintf(stderr, "raw image %s is not %s x %s x 3 bytes\n", path, opt.raw_h, opt.raw_w);
      return false;
    }
    img.height = static_cast<std::int32_t>(h);
    img.width = static_cast<std::int32_t>(w);
    img.pixels = std::move(bytes);
    return true;
  }
  auto ppm = edgegrasp::edge_fw::io::parse_ppm(bytes);
  if (!ppm) {
    std::fprintf(stderr, "image %s refused: %s\n", path, ppm.error().describe().c_str());
    return false;
  }
  img = std::move(*ppm);
  return true;
}

// Codec v2: the whole v2 FRAME data of `img` with `bundle`.
int encode_v2(const edgegrasp::int8::codec::CodecBundle& bundle,
              const edgegrasp::edge_fw::io::RgbImage& img, long threads, const char* out_path) {
  using namespace edgegrasp::edge_fw;
  auto enc = codec::LatentEncoderV2::create(bundle, img.height, img.width,
                                            edgegrasp::int8::kernels::best_isa(),
                                            {.threads = static_cast<std::uint32_t>(threads)});
  if (!enc) {
    std::fprintf(stderr, "cannot plan the v2 encoder: %s\n", enc.error().describe().c_str());
    return 2;
  }
  const auto data = enc->encode(img.pixels);
  if (!data) {
    std::fprintf(stderr, "cannot encode: %s\n", data.error().describe().c_str());
    return 2;
  }
  if (!write_all(out_path, *data)) return 2;
  const auto s = enc->latent_shape();
  const auto z = enc->z_shape();
  std::fprintf(stderr,
               "%dx%d -> latent %dx%dx%d, z %dx%dx%d -> %zu bytes (v2: z stream %zu B; %s, %u "
               "threads, %.1f MMAC)\n",
               img.height, img.width, s.h, s.w, s.c, z.h, z.w, z.c, data->size(), enc->z_bytes(),
               std::string(edgegrasp::int8::kernels::isa_name(enc->encoder().isa())).c_str(),
               enc->encoder().threads(), static_cast<double>(enc->macs()) / 1e6);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace edgegrasp::edge_fw;
  Options opt;
  if (argc < 4 || !parse_options(argc, argv, opt)) return usage();
  std::vector<std::uint8_t> model_bytes;
  if (!read_all(argv[1], model_bytes)) {
    std::fprintf(stderr, "model %s refused: %s: cannot be opened\n", argv[1], argv[1]);
    return 2;
  }
  io::RgbImage img;
  if (edgegrasp::int8::codec::selects_codec_bundle(argv[1], model_bytes)) {
    const Result<edgegrasp::int8::codec::CodecBundle> bundle =
        edgegrasp::int8::codec::parse_codec_bundle(model_bytes);
    if (!bundle) {
      std::fprintf(stderr, "model %s refused: %s\n", argv[1], bundle.error().describe().c_str());
      return 2;
    }
    if (!read_image(argv[2], opt, img)) return 2;
    return encode_v2(*bundle, img, opt.threads, argv[3]);
  }
  const Result<edgegrasp::int8::model::ModelFile> loaded =
      edgegrasp::int8::model::load_model(model_bytes);
  if (!loaded) {
    std::fprintf(stderr, "model %s refused: %s\n", argv[1], loaded.error().describe().c_str());
    return 2;
  }
  if (!read_image(argv[2], opt, img)) return 2;
  auto enc = edgegrasp::int8::model::Encoder::create(
      *loaded, img.height, img.width, edgegrasp::int8::kernels::best_isa(),
      {.threads = static_cast<std::uint32_t>(opt.threads)});
  if (!enc) {
    std::fprintf(stderr, "cannot plan the encoder: %s\n", enc.error().describe().c_str());
    return 2;
  }
  const auto latent = enc->run(img.pixels);
  if (!latent) {
    std::fprintf(stderr, "cannot encode: %s\n", latent.error().describe().c_str());
    return 2;
  }
  std::vector<std::uint8_t> stream(codec::max_bitstream_bytes(latent->size()));
  const auto r = codec::encode_latent(*latent, loaded->tables, stream);
  if (r.error != edgegrasp::entropy::Error::kOk) {
    std::fprintf(stderr, "entropy coding failed: %s\n",
                 std::string(edgegrasp::entropy::to_string(r.error)).c_str());
    return 2;
  }
  if (!write_all(argv[3], std::span(stream).first(r.bytes))) return 2;
  const auto s = enc->latent_shape();
  std::fprintf(stderr,
               "%dx%d -> latent %dx%dx%d -> %zu bytes (%s, %u threads, arena %zu B, weights %zu "
               "B)\n",
               img.height, img.width, s.h, s.w, s.c, r.bytes,
               std::string(edgegrasp::int8::kernels::isa_name(enc->isa())).c_str(), enc->threads(),
               enc->arena_bytes(), enc->packed_weight_bytes());
  return 0;
}
