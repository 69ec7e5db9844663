#include "edgegrasp/server/infer/pipeline.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <tuple>

#include "edgegrasp/protocol/limits.hpp"
#include "edgegrasp/protocol/payload.hpp"
#include "edgegrasp/server/infer/frame_input.hpp"

namespace edgegrasp::server::infer {
namespace {

using Clock = std::chrono::steady_clock;
using protocol::ErrorCode;

std::uint32_t micros(Clock::duration d) {
  const auto us = std::chrono::duration_cast<std::chrono::microseconds>(d).count();
  return static_cast<std::uint32_t>(std::clamp<std::int64_t>(us, 0, UINT32_MAX));
}
double seconds(Clock::duration d) {
  return std::chrono::duration<double>(d).count();
}

// One frame's progress through a batch.
struct Item {
  net::FrameOutcome outcome;
  Tensor image;                 // [1, 3, H, W] once prepared
  Clock::duration jpeg_time{};  // SPEC §5.4: decode_us is 0 for JPEG, so it counts as detect
  bool failed = false;
  void fail(ErrorCode code, std::string detail) {
    failed = true;
    outcome.status = net::FrameOutcome::Status::kFailed;
    outcome.error = code;
    outcome.detail = std::move(detail);
  }
};

}  // namespace

Pipeline::Pipeline(batch::BatcherOptions batching, const std::map<std::uint64_t, Codec>& codecs,
                   GraspDetector& detector, metrics::ServerMetrics& metrics)
    : codecs_(codecs), detector_(detector), metrics_(metrics) {
  batcher_ = std::make_unique<batch::DynamicBatcher<Job>>(
      batching, [this](std::vector<Job>& b) { run_batch(b); },
      [](Job&& job) {
        net::FrameOutcome out;
        out.status = net::FrameOutcome::Status::kDropped;
        job.done(std::move(out));
      },
      [](Job&& job) {
        net::FrameOutcome out;
        out.status = net::FrameOutcome::Status::kExpired;
        job.done(std::move(out));
      });
}

Pipeline::~Pipeline() {
  stop();
}

void Pipeline::stop() {
  batcher_->stop();
}

std::chrono::duration<double> Pipeline::warm_up(std::span<const std::pair<int, int>> sizes) {
  const auto t0 = Clock::now();
  for (const auto& [w, h] : sizes) {
    for (const auto& [id, codec] : codecs_) {
      if (codec.decoder == nullptr) continue;
      const std::int64_t f = codec.model.downsample;
      const Tensor latent({1, codec.model.latent_channels, (h + f - 1) / f, (w + f - 1) / f});
      (void)codec.decoder->run(Graph::kDecoder, std::span<const Tensor>(&latent, 1));
    }
    Tensor image({1, 3, h, w});
    std::fill(image.data.begin(), image.data.end(), 0.5f);
    (void)detector_.detect(image);
  }
  return Clock::now() - t0;
}

void Pipeline::submit(net::FrameWork work, std::function<void(net::FrameOutcome)> done) {
  const auto key = work.session_id;
  batcher_->submit(key, Job{std::move(work), std::move(done)});
}

void Pipeline::run_batch(std::vector<Job>& batch) {
  const auto start = Clock::now();
  metrics_.batch_size.observe(static_cast<double>(batch.size()));
  std::vector<Item> items(batch.size());
  for (std::size_t i = 0; i < batch.size(); ++i) {
    const auto waited = start - batch[i].work.received;
    items[i].outcome.grasps.queue_us = micros(waited);
    metrics_.queue_seconds.observe(seconds(waited));
  }

  // 1. Inputs. Latents of the same model and shape go through the decoder as one batch.
  std::map<std::tuple<std::uint64_t, int, int, int>, std::vector<std::size_t>> latent_groups;
  std::vector<Tensor> symbols(batch.size());
  for (std::size_t i = 0; i < batch.size(); ++i) {
    const auto& f = batch[i].work.frame;
    try {
      switch (f.scheme) {
        case protocol::Scheme::kLatent: {
          const auto codec = codecs_.find(batch[i].work.model_id);
          if (codec == codecs_.end() || codec->second.decoder == nullptr) {
            throw FrameError(ErrorCode::kUnsupportedScheme, "no decoder for this model");
          }
          const auto t0 = Clock::now();
          symbols[i] = latent_symbols(f, codec->second.model);
          items[i].outcome.grasps.decode_us = micros(Clock::now() - t0);  // entropy part
          latent_groups[{batch[i].work.model_id, f.channels, f.height, f.width}].push_back(i);
          break;
        }
        case protocol::Scheme::kRaw:
          items[i].image = raw_image(f);
          break;
        case protocol::Scheme::kJpeg: {
          const auto t0 = Clock::now();
          items[i].image = jpeg_image(f);
          items[i].jpeg_time = Clock::now() - t0;
          break;
        }
      }
    } catch (const FrameError& e) {
      items[i].fail(e.code(), e.what());
    } catch (const std::exception& e) {
      // Whatever else one peer's frame provokes (bad_alloc, a codec library's error) fails
      // that frame only, never the process.
      items[i].fail(ErrorCode::kInternal, std::string("frame refused: ") + e.what());
    }
  }
  for (auto& [key, members] : latent_groups) {
    std::vector<const Tensor*> parts;
    for (const auto i : members) parts.push_back(&symbols[i]);
    const auto t0 = Clock::now();
    try {
      const Tensor in = stack(parts);
      Backend* decoder = codecs_.at(std::get<0>(key)).decoder;
      const auto out = decoder->run(Graph::kDecoder, std::span<const Tensor>(&in, 1));
      if (out.empty() || out[0].shape.size() != 4 || out[0].shape[0] != in.shape[0] ||
          out[0].shape[1] != 3) {
        throw std::runtime_error("decoder output has an unexpected shape");
      }
      for (std::size_t k = 0; k < members.size(); ++k) {
        const auto& f = batch[members[k]].work.frame;
        if (out[0].shape[2] < f.image_height || out[0].shape[3] < f.image_width) {
          items[members[k]].fail(ErrorCode::kBadField, "decoded image smaller than the frame's");
          continue;
        }
        items[members[k]].image =
            crop_image(out[0], static_cast<std::int64_t>(k), f.image_height, f.image_width);
      }
    } catch (const std::exception& e) {
      spdlog::error("decoder failed on a batch of {}: {}", members.size(), e.what());
      for (const auto i : members) items[i].fail(ErrorCode::kInternal, e.what());
    }
    const auto took = Clock::now() - t0;
    for (const auto i : members) {
      items[i].outcome.grasps.decode_us += micros(took);
      metrics_.decode_seconds.observe(items[i].outcome.grasps.decode_us * 1e-6);
    }
  }

  // 2. Detection, batched by image size.
  std::map<std::pair<std::int64_t, std::int64_t>, std::vector<std::size_t>> size_groups;
  for (std::size_t i = 0; i < items.size(); ++i) {
    if (!items[i].failed)
      size_groups[{items[i].image.shape[2], items[i].image.shape[3]}].push_back(i);
  }
  for (auto& [size, members] : size_groups) {
    std::vector<const Tensor*> parts;
    for (const auto i : members) parts.push_back(&items[i].image);
    const auto t0 = Clock::now();
    try {
      auto grasps = detector_.detect(stack(parts));
      if (grasps.size() != members.size()) throw std::runtime_error("detector lost images");
      for (std::size_t k = 0; k < members.size(); ++k) {
        auto& g = grasps[k];
        if (g.size() > protocol::kMaxGrasps) g.resize(protocol::kMaxGrasps);
        // The detector's output is checked here, at the boundary, against the wire's own rules
        // (finite, in range): a NaN from a model fails that frame, it never reaches encode().
        protocol::Grasps answer;
        answer.grasps = std::move(g);
        if (const auto check = protocol::validate(protocol::Message{answer}); !check) {
          spdlog::error("detector output refused: {}", check.detail);
          items[members[k]].fail(ErrorCode::kInternal, "detector output refused: " + check.detail);
          continue;
        }
        items[members[k]].outcome.grasps.grasps = std::move(answer.grasps);
      }
    } catch (const std::exception& e) {
      spdlog::error("detector failed on a batch of {}: {}", members.size(), e.what());
      for (const auto i : members) items[i].fail(ErrorCode::kInternal, e.what());
    }
    const auto took = Clock::now() - t0;
    for (const auto i : members) {
      items[i].outcome.grasps.detect_us = micros(took + items[i].jpeg_time);
      metrics_.detect_seconds.observe(seconds(took + items[i].jpeg_time));
    }
  }

  for (std::size_t i = 0; i < batch.size(); ++i) batch[i].done(std::move(items[i].outcome));
}

}  // namespace edgegrasp::server::infer
