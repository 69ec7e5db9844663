#include "edgegrasp/server/infer/latent_decoder.hpp"

#include <spdlog/spdlog.h>

#include <stdexcept>
#include <string>

#include "edgegrasp/entropy/rans_decoder.hpp"

namespace edgegrasp::server::infer {

using protocol::ErrorCode;

void check_latent_shape(const protocol::Frame& frame, const CodecModel& model) {
  if (frame.channels != model.latent_channels) {
    throw FrameError(ErrorCode::kBadField, "latent channels " + std::to_string(frame.channels) +
                                               " != the model's " +
                                               std::to_string(model.latent_channels));
  }
  // The shape is the model's for this image size, exactly (the encoder pads to a multiple of
  // the downsampling, models/FORMAT.md), and checked before anything is allocated: a FRAME that
  // declares a huge latent for a small image is refused here, not by the allocator.
  check_image_size(frame);
  const std::size_t f = model.downsample;
  const std::size_t want_h = (std::size_t{frame.image_height} + f - 1) / f;
  const std::size_t want_w = (std::size_t{frame.image_width} + f - 1) / f;
  if (frame.height != want_h || frame.width != want_w) {
    throw FrameError(ErrorCode::kBadField, "latent is " + std::to_string(frame.height) + "x" +
                                               std::to_string(frame.width) + ", the model makes " +
                                               std::to_string(want_h) + "x" +
                                               std::to_string(want_w) + " for a " +
                                               std::to_string(frame.image_height) + "x" +
                                               std::to_string(frame.image_width) + " image");
  }
}

void symbols_to_nchw(std::span<const std::int8_t> nhwc, std::size_t channels, std::size_t rows,
                     std::size_t cols, std::span<float> nchw) {
  if (nhwc.size() != channels * rows * cols || nchw.size() != nhwc.size())
    throw std::invalid_argument("symbols_to_nchw: sizes");
  for (std::size_t y = 0; y < rows; ++y) {
    for (std::size_t x = 0; x < cols; ++x) {
      for (std::size_t ch = 0; ch < channels; ++ch) {
        nchw[(ch * rows + y) * cols + x] = static_cast<float>(nhwc[(y * cols + x) * channels + ch]);
      }
    }
  }
}

void decode_symbols(const protocol::Frame& frame, const CodecModel& model, std::span<float> nchw,
                    std::vector<std::int8_t>& scratch) {
  if (model.version != CodecVersion::kV1)
    throw std::invalid_argument("decode_symbols: a v2 model (use LatentDecoderV2Pool)");
  const std::size_t channels = frame.channels, rows = frame.height, cols = frame.width;
  scratch.resize(channels * rows * cols);
  if (nchw.size() != scratch.size()) throw std::invalid_argument("decode_symbols: slot size");
  const auto result = entropy::rans_decode(frame.data, model.tables, scratch);
  if (result.error != entropy::Error::kOk) {
    throw FrameError(ErrorCode::kBadField,
                     "latent bitstream refused: " + std::string(entropy::to_string(result.error)));
  }
  symbols_to_nchw(scratch, channels, rows, cols, nchw);
}

Tensor latent_symbols(const protocol::Frame& frame, const CodecModel& model) {
  check_latent_shape(frame, model);
  Tensor t({1, frame.channels, frame.height, frame.width});
  if (model.version == CodecVersion::kV2) {
    LatentDecoderV2Pool(model).decode(frame, t.data);
  } else {
    std::vector<std::int8_t> scratch;
    decode_symbols(frame, model, t.data, scratch);
  }
  return t;
}

LatentDecoder::LatentDecoder(const CodecModel& model, Backend& backend)
    : model_(model), backend_(backend) {
  if (model.version == CodecVersion::kV2) v2_.emplace(model);
}

void LatentDecoder::decode(std::span<const protocol::Frame* const> frames, Batch& out) const {
  out.slots.assign(frames.size(), Slot{});
  if (frames.empty()) return;
  const protocol::Frame& first = *frames.front();
  const std::size_t slot_size = std::size_t{first.channels} * first.height * first.width;

  // 1. Entropy: each stream into the next free slot; a refused frame leaves no gap.
  Tensor symbols(
      {static_cast<std::int64_t>(frames.size()), first.channels, first.height, first.width});
  std::vector<std::int64_t> batch_index(frames.size(), -1);
  std::vector<std::int8_t> scratch;
  std::size_t filled = 0;
  for (std::size_t i = 0; i < frames.size(); ++i) {
    const auto t0 = Clock::now();
    try {
      const auto slot = std::span<float>(symbols.data).subspan(filled * slot_size, slot_size);
      if (v2_) {
        v2_->decode(*frames[i], slot);
      } else {
        decode_symbols(*frames[i], model_, slot, scratch);
      }
      batch_index[i] = static_cast<std::int64_t>(filled++);
    } catch (const FrameError& e) {
      out.slots[i].error = e;
    } catch (const std::exception& e) {
      out.slots[i].error =
          FrameError(ErrorCode::kInternal, std::string("frame refused: ") + e.what());
    }
    out.slots[i].entropy_time = Clock::now() - t0;
  }
  if (filled == 0) return;
  symbols.shape[0] = static_cast<std::int64_t>(filled);
  symbols.data.resize(filled * slot_size);
  for (std::size_t i = 0; i < frames.size(); ++i) out.slots[i].reached_graph = batch_index[i] >= 0;

  // 2. The graph, once for the batch; 3. each image cropped to its frame (a view).
  const auto t0 = Clock::now();
  try {
    auto outputs = backend_.run(Graph::kDecoder, std::span<const Tensor>(&symbols, 1));
    if (outputs.empty() || outputs[0].shape.size() != 4 ||
        outputs[0].shape[0] != symbols.shape[0] || outputs[0].shape[1] != 3) {
      throw std::runtime_error("decoder output has an unexpected shape");
    }
    out.images = std::move(outputs[0]);
    for (std::size_t i = 0; i < frames.size(); ++i) {
      if (batch_index[i] < 0) continue;
      const auto& f = *frames[i];
      if (out.images.shape[2] < f.image_height || out.images.shape[3] < f.image_width) {
        out.slots[i].error =
            FrameError(ErrorCode::kBadField, "decoded image smaller than the frame's");
        continue;
      }
      out.slots[i].image = ImageView{&out.images, batch_index[i], f.image_height, f.image_width};
    }
  } catch (const std::exception& e) {
    spdlog::error("decoder failed on a batch of {}: {}", filled, e.what());
    for (std::size_t i = 0; i < frames.size(); ++i) {
      if (batch_index[i] >= 0) out.slots[i].error = FrameError(ErrorCode::kInternal, e.what());
    }
  }
  out.graph_time = Clock::now() - t0;
}

void LatentDecoder::warm_up(int width, int height) const {
  const std::int64_t f = model_.downsample;
  const std::int64_t h = (height + f - 1) / f, w = (width + f - 1) / f;
  if (v2_) v2_->prepare(static_cast<int>(h), static_cast<int>(w));
  const Tensor latent({1, model_.latent_channels, h, w});
  (void)backend_.run(Graph::kDecoder, std::span<const Tensor>(&latent, 1));
}

}  // namespace edgegrasp::server::infer
