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

#include "edgegrasp/entropy/coding_tables.hpp"
#include "edgegrasp/int8/model/graph_runner.hpp"
#include "edgegrasp/int8/model/model_file.hpp"
#include "edgegrasp/int8/result.hpp"

namespace edgegrasp::int8::codec {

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
// h_s's last two ops are a DEPTH_TO_SPACE and a CONV (FORMAT.md section 4, "Hyper-decoder
// files"): the runner `head` runs every op before them, this class the D2S and the crop of its
// output to the latent's size (a copy), and the runner `tail` the last conv on the cropped grid.
class ScaleIndexer {
 public:
  // For a latent of latent_h × latent_w: ẑ is latent / up rounded up, up being h_s's upsampling
  // (the product of its DEPTH_TO_SPACE blocks over the product of its conv strides, 4 for
  // hyperprior.HyperDecoder). Refuses (kInvalidArgument, where "scale indexer") a model whose input
  // is not an int8 tensor, that does not upsample by one whole factor, or whose last ops are not
  // CONV → D2S → CONV; and whatever GraphRunner::create refuses at these sizes.
  static Result<ScaleIndexer> create(const model::ModelFile& h_s, std::int32_t latent_h,
                                     std::int32_t latent_w, kernels::Isa isa,
                                     const model::RunnerOptions& options = {});

  // k for every element of y (NHWC raster order, y's layout), a view valid until the next call;
  // refuses a ẑ of the wrong size.
  Result<std::span<const std::uint8_t>> run(std::span<const std::int8_t> z_hat);

  // h_s's int8 output v of the last run() (k = scale_index(v) elementwise).
  std::span<const std::int8_t> codes() const noexcept { return tail_.tensor(1); }
  // Tensor t of h_s's file as its op wrote it in the last run() (the last D2S's output uncropped);
  // every one survives the run only with ArenaPlan::kKeepAll.
  std::span<const std::int8_t> tensor(std::uint32_t t) const noexcept;
  model::TensorShape z_shape() const noexcept { return head_.tensor_shape(0); }
  std::uint64_t macs() const noexcept { return head_.macs() + tail_.macs(); }

 private:
  ScaleIndexer(model::GraphRunner head, model::GraphRunner tail) noexcept
      : head_(std::move(head)), tail_(std::move(tail)) {}
  model::GraphRunner head_;  // h_s's ops up to the conv before the last D2S
  model::GraphRunner tail_;  // the last conv
  kernels::DepthToSpaceParams d2s_;
  std::uint32_t grid_tensor_ = 0, v_tensor_ = 0;  // tensor ids in h_s's file
  std::vector<std::int8_t> grid_;                 // the last D2S's output, up·hz × up·wz
  std::vector<std::int8_t> cropped_;              // its top-left latent_h × latent_w
  std::int32_t latent_h_ = 0, latent_w_ = 0;
  std::vector<std::uint8_t> index_;
};

}  // namespace edgegrasp::int8::codec
