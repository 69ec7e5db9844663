#pragma once
// LATENT frames -> images, for one codec operating point: the latent shape check, rANS decoding
// straight into the decoder's input batch, the decoder graph, and the crop to each frame's image
// (SPEC.md §5.3, models/FORMAT.md §2-3).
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
#include "edgegrasp/server/infer/tensor.hpp"

namespace edgegrasp::server::infer {

// The one latent shape check: C is the model's channel count and h x w is exactly
// ceil(image_height / f) x ceil(image_width / f), the image at most kMaxImagePixels. Throws
// FrameError(bad_field); allocates nothing, so a FRAME declaring a huge latent is refused here.
void check_latent_shape(const protocol::Frame& frame, const CodecModel& model);

// rANS-decodes the C·h·w symbols of a frame that passed check_latent_shape() (NHWC raster order
// on the wire) into `nchw` (C·h·w floats, NCHW). `scratch` holds the int8 symbols (resized as
// needed: reuse it across frames). Throws FrameError(bad_field) for a corrupt stream.
void decode_symbols(const protocol::Frame& frame, const CodecModel& model, std::span<float> nchw,
                    std::vector<std::int8_t>& scratch);

// check_latent_shape + decode_symbols into a fresh float32 NCHW [1, C, h, w].
Tensor latent_symbols(const protocol::Frame& frame, const CodecModel& model);

using Clock = std::chrono::steady_clock;

class LatentDecoder {
 public:
  // `model` and `backend` (holding Graph::kDecoder) must outlive the decoder.
  LatentDecoder(const CodecModel& model, Backend& backend) : model_(model), backend_(backend) {}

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
  void decode(std::span<const protocol::Frame* const> frames, Batch& out) const;

  // Runs the graph once on zeros at the latent shape of a width x height image.
  void warm_up(int width, int height) const;

 private:
  const CodecModel& model_;
  Backend& backend_;
};

}  // namespace edgegrasp::server::infer
