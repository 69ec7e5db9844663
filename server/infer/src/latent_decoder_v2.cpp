// The one server file that uses the integer runtime (int8/: the codec bundle, the v2 stream
// decoder on the kernels and graph runner), the library the edge encodes with.
#include "edgegrasp/server/infer/latent_decoder_v2.hpp"

#include <algorithm>
#include <list>
#include <mutex>
#include <new>
#include <stdexcept>
#include <string>
#include <utility>

#include "edgegrasp/int8/codec/codec_bundle.hpp"
#include "edgegrasp/int8/codec/latent_stream_v2.hpp"
#include "edgegrasp/int8/kernels/conv2d.hpp"
#include "edgegrasp/server/infer/frame_input.hpp"
#include "edgegrasp/server/infer/latent_decoder.hpp"

namespace edgegrasp::server::infer {

namespace ec = int8::codec;
using protocol::ErrorCode;

// The bundle as the runtime's parser returns it. The encoder's weights are not used here, but the
// runtime's decoder takes the whole bundle (and its latent C and Δ come from the encoder).
struct HyperModel {
  ec::CodecBundle bundle;
};

namespace {

// "where: what" in the runtime's own words (its messages name the field and the value).
std::string describe(const int8::Error& e) {
  return e.describe();
}

}  // namespace

bool looks_like_codec_bundle(std::span<const std::uint8_t> file) noexcept {
  return ec::looks_like_codec_bundle(file);
}

CodecModel parse_codec_bundle(std::span<const std::uint8_t> file) {
  auto parsed = ec::parse_codec_bundle(file);
  if (!parsed) throw std::runtime_error("codec bundle: " + describe(parsed.error()));
  auto hyper = std::make_shared<HyperModel>(HyperModel{std::move(parsed).value()});
  const auto& encoder = hyper->bundle.encoder;
  CodecModel m;
  m.model_id = ec::wire_model_id(hyper->bundle);
  m.version = CodecVersion::kV2;
  m.downsample = encoder.downsample;
  m.latent_channels = static_cast<std::uint16_t>(encoder.latent_channels());
  m.pad_rule = static_cast<std::uint8_t>(encoder.pad_rule);
  m.latent_step = encoder.latent_step();
  m.hyper = std::move(hyper);
  return m;
}

struct LatentDecoderV2Pool::State {
  struct Idle {
    std::int32_t h = 0, w = 0;
    std::unique_ptr<ec::LatentDecoderV2> decoder;
  };

  std::shared_ptr<const HyperModel> model;
  int8::kernels::Isa isa = int8::kernels::best_isa();
  mutable std::mutex mutex;
  std::list<Idle> idle;  // most recently used first, at most kMaxIdle

  // An idle decoder of this size, or a new one (planned outside the lock: it allocates).
  std::unique_ptr<ec::LatentDecoderV2> acquire(std::int32_t h, std::int32_t w) {
    {
      const std::lock_guard lock(mutex);
      const auto it = std::find_if(idle.begin(), idle.end(),
                                   [&](const Idle& i) { return i.h == h && i.w == w; });
      if (it != idle.end()) {
        auto decoder = std::move(it->decoder);
        idle.erase(it);
        return decoder;
      }
    }
    auto made = ec::LatentDecoderV2::create(model->bundle, h, w, isa);
    if (!made) {
      throw FrameError(ErrorCode::kBadField, "no v2 decoder for a " + std::to_string(h) + "x" +
                                                 std::to_string(w) +
                                                 " latent: " + describe(made.error()));
    }
    return std::make_unique<ec::LatentDecoderV2>(std::move(made).value());
  }

  void release(std::int32_t h, std::int32_t w, std::unique_ptr<ec::LatentDecoderV2> decoder) {
    std::unique_ptr<ec::LatentDecoderV2> evicted;  // freed outside the lock
    const std::lock_guard lock(mutex);
    idle.push_front(Idle{h, w, std::move(decoder)});
    if (idle.size() > kMaxIdle) {
      evicted = std::move(idle.back().decoder);
      idle.pop_back();
    }
  }

  // A decoder checked out for one frame, handed back however the frame ends.
  class Checkout {
   public:
    Checkout(State& state, std::int32_t h, std::int32_t w)
        : state_(state), h_(h), w_(w), decoder_(state.acquire(h, w)) {}
    ~Checkout() {
      try {
        state_.release(h_, w_, std::move(decoder_));
      } catch (const std::bad_alloc&) {
        // Not kept: the next frame of this size plans a new one.
      }
    }
    Checkout(const Checkout&) = delete;
    Checkout& operator=(const Checkout&) = delete;
    ec::LatentDecoderV2& operator*() const { return *decoder_; }

   private:
    State& state_;
    std::int32_t h_, w_;
    std::unique_ptr<ec::LatentDecoderV2> decoder_;
  };
};

LatentDecoderV2Pool::LatentDecoderV2Pool(const CodecModel& model)
    : state_(std::make_unique<State>()) {
  if (model.version != CodecVersion::kV2 || !model.hyper)
    throw std::invalid_argument("LatentDecoderV2Pool: not a v2 codec");
  state_->model = model.hyper;
}

LatentDecoderV2Pool::~LatentDecoderV2Pool() = default;
LatentDecoderV2Pool::LatentDecoderV2Pool(LatentDecoderV2Pool&&) noexcept = default;
LatentDecoderV2Pool& LatentDecoderV2Pool::operator=(LatentDecoderV2Pool&&) noexcept = default;

void LatentDecoderV2Pool::decode(const protocol::Frame& frame, std::span<float> nchw) const {
  const std::size_t channels = frame.channels, rows = frame.height, cols = frame.width;
  if (nchw.size() != channels * rows * cols)
    throw std::invalid_argument("LatentDecoderV2Pool::decode: slot size");
  const State::Checkout decoder(*state_, frame.height, frame.width);
  const auto y = (*decoder).decode(frame.data);
  if (!y) {
    throw FrameError(ErrorCode::kBadField, "v2 latent stream refused: " + describe(y.error()));
  }
  if (y.value().size() != nchw.size()) {
    throw std::logic_error("v2 decoder returned " + std::to_string(y.value().size()) +
                           " symbols for a " + std::to_string(nchw.size()) + "-symbol latent");
  }
  symbols_to_nchw(y.value(), channels, rows, cols, nchw);
}

void LatentDecoderV2Pool::prepare(int latent_h, int latent_w) const {
  const State::Checkout decoder(*state_, latent_h, latent_w);
}

std::size_t LatentDecoderV2Pool::idle() const {
  const std::lock_guard lock(state_->mutex);
  return state_->idle.size();
}

}  // namespace edgegrasp::server::infer
