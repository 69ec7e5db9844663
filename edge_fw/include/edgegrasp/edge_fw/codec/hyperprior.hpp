#pragma once
// Codec v2's integer hyper path (training/codec/hyperprior.py; golden vectors from
// training/codec/golden_v2.py in tests/data/codec_v2/): the hyper-encoder h_a turns the int8 latent
// y into the side information ẑ (coded with h_a's factorized tables, encode_latent()), and the
// hyper-decoder h_s turns ẑ into one int8 code v per element of y, whose scale index
// k = (v + 128) >> 2 picks y's rANS table (entropy::rans_encode_indexed with the 64 scale tables).
// Both networks are format version 2 model files (an int8 input, DEPTH_TO_SPACE) run by the int8
// GraphRunner, so v and k are the same bits on every target and every Isa. After create(), run()
// allocates nothing.

#include <cstdint>
#include <span>
#include <vector>

#include "edgegrasp/edge_fw/model/graph_runner.hpp"
#include "edgegrasp/edge_fw/model/model_file.hpp"
#include "edgegrasp/edge_fw/result.hpp"
#include "edgegrasp/entropy/coding_tables.hpp"

namespace edgegrasp::edge_fw::codec {

// The scale tables' count: k = (v + 128) >> 2 maps int8 codes onto 0 … 63.
inline constexpr std::uint32_t kScaleLevels = 64;

constexpr std::uint8_t scale_index(std::int8_t v) noexcept {
  return static_cast<std::uint8_t>((static_cast<std::int32_t>(v) + 128) >> 2);
}

// h_a on the edge: y [h][w][C] → ẑ [h/4 rounded up][w/4 rounded up][Z] (the strides of its convs).
class HyperEncoder {
 public:
  // Refuses (kInvalidArgument, where "hyper-encoder") a model whose input is not an int8 tensor,
  // and whatever GraphRunner::create refuses for a latent of latent_h × latent_w.
  static Result<HyperEncoder> create(const model::ModelFile& h_a, std::int32_t latent_h,
                                     std::int32_t latent_w, kernels::Isa isa,
                                     const model::RunnerOptions& options = {});

  // ẑ (NHWC int8, z_shape()), a view valid until the next call; refuses a y of the wrong size.
  Result<std::span<const std::int8_t>> run(std::span<const std::int8_t> y) {
    return runner_.run_tensor(y);
  }
  model::TensorShape z_shape() const noexcept { return runner_.latent_shape(); }
  // ẑ's factorized per-channel tables (the file's ENTR section).
  const entropy::CodingTables& z_tables() const noexcept { return z_tables_; }
  const model::GraphRunner& runner() const noexcept { return runner_; }

 private:
  HyperEncoder(model::GraphRunner r, entropy::CodingTables t)
      : runner_(std::move(r)), z_tables_(std::move(t)) {}
  model::GraphRunner runner_;
  entropy::CodingTables z_tables_;  // a copy: the model file need not outlive this
};

// h_s on the edge and the server: ẑ → the codes v → the scale index of every element of y.
class ScaleIndexer {
 public:
  // For a latent of latent_h × latent_w: ẑ is latent / up (rounded up), up being h_s's upsampling
  // (the product of its DEPTH_TO_SPACE blocks over the product of its conv strides, 4 for
  // hyperprior.HyperDecoder). Refuses (kInvalidArgument, where "scale indexer") a model whose input
  // is not an int8 tensor or that does not upsample by a whole factor, and (kUnsupportedShape) a
  // latent whose sides are not multiples of up: FORMAT.md has no crop op yet, and Python's h_s
  // crops its 1/8 grid before the last conv for such sizes.
  static Result<ScaleIndexer> create(const model::ModelFile& h_s, std::int32_t latent_h,
                                     std::int32_t latent_w, kernels::Isa isa,
                                     const model::RunnerOptions& options = {});

  // k for every element of y (NHWC raster order, y's layout), a view valid until the next call;
  // refuses a ẑ of the wrong size.
  Result<std::span<const std::uint8_t>> run(std::span<const std::int8_t> z_hat);

  // h_s's int8 output v of the last run() (k = scale_index(v) elementwise).
  std::span<const std::int8_t> codes() const noexcept { return runner_.tensor(v_tensor_); }
  model::TensorShape z_shape() const noexcept { return runner_.tensor_shape(0); }
  const model::GraphRunner& runner() const noexcept { return runner_; }

 private:
  ScaleIndexer(model::GraphRunner r, std::uint32_t v_tensor, std::size_t elements)
      : runner_(std::move(r)), v_tensor_(v_tensor), index_(elements) {}
  model::GraphRunner runner_;
  std::uint32_t v_tensor_;
  std::vector<std::uint8_t> index_;
};

}  // namespace edgegrasp::edge_fw::codec
