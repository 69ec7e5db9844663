#pragma once
// Codec v2 LATENT data -> y, for one bundle (models/FORMAT.md §5, "The v2 latent bitstream"): the
// v2 header, ẑ decoded with h_a's tables, h_s run on ẑ by the integer runtime, then y decoded
// with the scale tables h_s picks. It is the runtime's decoder (int8's LatentDecoderV2, the edge's
// arithmetic), so the server's y is the edge's, bit for bit, on every target. The runtime's types
// stay inside latent_decoder_v2.cpp (the one server file that includes them).
//
// A decoder is planned for one latent size and is not thread-safe; the pool makes one per
// (h, w) on first use and keeps the most recently used idle ones, so each batcher worker checks
// one out for a frame and hands it back. A peer that cycles through sizes makes the pool
// re-plan (its cost bounded by the frame rate), never grow past kMaxIdle.
#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>

#include "edgegrasp/protocol/messages.hpp"
#include "edgegrasp/server/infer/codec_model.hpp"

namespace edgegrasp::server::infer {

class LatentDecoderV2Pool {
 public:
  static constexpr std::size_t kMaxIdle = 8;  // idle decoders kept, all sizes together

  // `model` is a v2 CodecModel (throws std::invalid_argument otherwise).
  explicit LatentDecoderV2Pool(const CodecModel& model);
  ~LatentDecoderV2Pool();
  LatentDecoderV2Pool(LatentDecoderV2Pool&&) noexcept;
  LatentDecoderV2Pool& operator=(LatentDecoderV2Pool&&) noexcept;

  // Decodes y of a frame that passed check_latent_shape into `nchw` (C·h·w floats, NCHW: the
  // decoder graph's input, converted as decode_symbols converts v1's). Throws
  // FrameError(bad_field) with the decoder's reason for anything the v2 layout refuses (stream
  // version, reserved bytes, z_bytes, a corrupt ẑ or y stream). Thread-safe.
  void decode(const protocol::Frame& frame, std::span<float> nchw) const;

  // Plans (and keeps idle) the decoder for a latent of latent_h x latent_w, so the first frame
  // of that size does not pay for it (the warm-up). Throws std::runtime_error if the bundle
  // cannot run at that size.
  void prepare(int latent_h, int latent_w) const;

  // Idle decoders held now (tests).
  [[nodiscard]] std::size_t idle() const;

 private:
  struct State;
  std::unique_ptr<State> state_;
};

}  // namespace edgegrasp::server::infer
