#pragma once
// LATENT frames -> images, for one codec operating point: the latent shape check, rANS decoding
// straight into the decoder's input batch (v1: y with the model file's tables; v2: the bundle's
// integer hyper path, latent_decoder_v2.hpp), the decoder graph, and the crop to each frame's
// image (SPEC.md §5.3, models/FORMAT.md §2-3, §5).
#include <chrono>
#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include "edgegrasp/protocol/messages.hpp"
#include "edgegrasp/server/infer/backend.hpp"
#include "edgegrasp/server/infer/codec_model.hpp"
#include "edgegrasp/server/infer/frame_input.hpp"
#include "edgegrasp/server/infer/image_batch.hpp"
#include "edgegrasp/server/infer/latent_decoder_v2.hpp"
#include "edgegrasp/server/infer/tensor.hpp"

namespace edgegrasp::server::infer {

// The one latent shape check: C is the model's channel count and h x w is exactly
// ceil(image_height / f) x ceil(image_width / f), the image at most kMaxImagePixels. Throws
// FrameError(bad_field); allocates nothing, so a FRAME declaring a huge latent is refused here.
void check_latent_shape(const protocol::Frame& frame, const CodecModel& model);

// The decoder graph's input from y's int8 symbols: NHWC raster order (the wire's) to float NCHW.
void symbols_to_nchw(std::span<const std::int8_t> nhwc, std::size_t channels, std::size_t rows,
                     std::size_t cols, std::span<float> nchw);

// rANS-decodes the C·h·w symbols of a v1 frame that passed check_latent_shape() (NHWC raster
// order on the wire) into `nchw` (C·h·w floats, NCHW). `scratch` holds the int8 symbols (resized
// as needed: reuse it across frames). Throws FrameError(bad_field) for a corrupt stream, and
// std::invalid_argument for a v2 model (LatentDecoderV2Pool decodes those).
void decode_symbols(const protocol::Frame& frame, const CodecModel& model, std::span<float> nchw,
                    std::vector<std::int8_t>& scratch);

// check_latent_shape + decoding (v1 or v2, by the model) into a fresh float32 NCHW [1, C, h, w].
Tensor latent_symbols(const protocol::Frame& frame, const CodecModel& model);

using Clock = std::chrono::steady_clock;

class LatentDecoder {
 public:
  // `model` and `backend` (holding Graph::kDecoder) must outlive the decoder.
  LatentDecoder(const CodecModel& model, Backend& backend);

  [[nodiscard]] const CodecModel& model() const { return model_; }

  // One frame of a decode() call.
  struct Slot {
    std::optional<FrameError> error;  // the frame failed; then `image` is empty
    ImageView image;                  // the frame's image: a crop of Batch::images, not a copy
    Clock::duration entropy_time{};   // this frame's rANS decode
    bool reached_graph = false;       // its symbols went through the decoder graph
  };
  // A decode() call's result. Not copyable or movable: the slots' views point into `images`.
  struct Batch {
    Batch() = default;
    Batch(const Batch&) = delete;
    Batch& operator=(const Batch&) = delete;
    Tensor images;            // the decoder graph's output [n, 3, f·h, f·w]
    std::vector<Slot> slots;  // one per frame given, in order
    Clock::duration graph_time{};
  };

  // Decodes frames of one latent shape (each passing check_latent_shape) as one batch: every
  // bitstream straight into its slot of one [n, C, h, w] input, the graph once, then each image
  // cropped to its frame's size. A corrupt stream or a decoded image smaller than the frame's
  // fails that frame (bad_field); a failing graph fails every frame that reached it (internal).
  // A slot's entropy_time is all of its bitstream's decoding: for v2 the ẑ stream, h_s and the
  // y stream. Thread-safe (the batcher's workers share a decoder).
  void decode(std::span<const protocol::Frame* const> frames, Batch& out) const;

  // Runs the graph once on zeros at the latent shape of a width x height image; for v2 also
  // plans the hyper path's decoder for that latent size.
  void warm_up(int width, int height) const;

 private:
  const CodecModel& model_;
  Backend& backend_;
  std::optional<LatentDecoderV2Pool> v2_;  // v2 models only
};

}  // namespace edgegrasp::server::infer
