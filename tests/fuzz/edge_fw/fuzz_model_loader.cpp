// libFuzzer target for edgegrasp::int8::model::load_model. Seeds: tests/data/fuzz_model_loader/, a
// hand-made 4-op model and the random/shipped encoders shrunk to 8 channels (same ops, kernels,
// strides, activations, requantization and entropy tables; make_seed_models.py writes them).
// With the full 266 KB models as seeds each input cost SHA-256 + CRC over 266 KB (twice when
// resealed), a weight repack and a frame through 64-wide layers: ~8 000 inputs a minute.
//
// The CRC and the model id reject almost every mutation, so an input refused for either is
// loaded a second time resealed (id and CRC recomputed over the mutated bytes): that lets the
// fuzzer reach every structural check behind them.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "edgegrasp/int8/model/graph_runner.hpp"
#include "edgegrasp/int8/model/model_loader.hpp"
#include "edgegrasp/protocol/crc32c.hpp"

#if EDGEGRASP_FUZZ_HAVE_OPENSSL
#include <openssl/sha.h>
#endif

namespace {

using namespace edgegrasp::int8;

void check_and_run(const std::vector<std::uint8_t>& bytes) {
  const edgegrasp::int8::Result<edgegrasp::int8::model::ModelFile> r =
      edgegrasp::int8::model::load_model(bytes);
  if (r.ok() != (r.error().code == edgegrasp::int8::ErrorCode::kOk)) std::abort();
  if (!r) {
    // every refusal names its field
    if (r.error().where.empty() || r.error().message.empty()) std::abort();
    return;
  }
  auto enc =
      edgegrasp::int8::model::GraphRunner::create(*r, 17, 23, edgegrasp::int8::kernels::best_isa());
  if (!enc) return;
  std::vector<std::uint8_t> rgb(17 * 23 * 3, 77);
  const auto latent = enc->run(rgb);
  if (!latent || latent->size() != enc->latent_shape().elements()) std::abort();
}

// Inputs are capped at 16 KiB unless the command line sets -max_len: the seeds are ≤ 7 KB, a
// model of every op kind fits in 16 KiB (so every check stays reachable), and libFuzzer would
// otherwise take the largest file of a stale corpus (266 KB) as its bound.
char max_len_arg[] = "-max_len=16384";

}  // namespace

extern "C" int LLVMFuzzerInitialize(int* argc, char*** argv) {
  // libFuzzer parses its flags after this returns, from *argv.
  static std::vector<char*> args;
  args.assign(*argv, *argv + *argc);
  for (char* a : args) {
    if (std::strncmp(a, "-max_len=", 9) == 0) return 0;
  }
  args.insert(args.begin() + 1, max_len_arg);
  args.push_back(nullptr);
  *argc += 1;
  *argv = args.data();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::vector<std::uint8_t> bytes(data, data + size);
  const edgegrasp::int8::Result<edgegrasp::int8::model::ModelFile> first =
      edgegrasp::int8::model::load_model(bytes);
  if (first.error().code != edgegrasp::int8::ErrorCode::kCrcMismatch &&
      first.error().code != edgegrasp::int8::ErrorCode::kModelIdMismatch) {
    check_and_run(bytes);
    return 0;
  }
  if (bytes.size() < 48) return 0;
#if EDGEGRASP_FUZZ_HAVE_OPENSSL
  std::uint8_t digest[SHA256_DIGEST_LENGTH];
  SHA256(bytes.data() + 32, bytes.size() - 32, digest);
  std::memcpy(bytes.data() + 24, digest, 8);
#endif
  const std::uint32_t crc = edgegrasp::protocol::crc32c(std::span(bytes).subspan(24));
  for (std::size_t i = 0; i < 4; ++i) bytes[20 + i] = static_cast<std::uint8_t>(crc >> (8 * i));
  check_and_run(bytes);
  return 0;
}
