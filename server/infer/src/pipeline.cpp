#include "edgegrasp/server/infer/pipeline.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <tuple>

#include "edgegrasp/protocol/limits.hpp"
#include "edgegrasp/protocol/payload.hpp"
#include "edgegrasp/server/infer/frame_input.hpp"
#include "edgegrasp/server/infer/image_batch.hpp"

namespace edgegrasp::server::infer {
namespace {

using protocol::ErrorCode;

std::uint32_t micros(Clock::duration d) {
  const auto us = std::chrono::duration_cast<std::chrono::microseconds>(d).count();
  return static_cast<std::uint32_t>(std::clamp<std::int64_t>(us, 0, UINT32_MAX));
}
double seconds(Clock::duration d) {
  return std::chrono::duration<double>(d).count();
}

}  // namespace

struct Pipeline::Item {
  const net::FrameJob* job = nullptr;
  net::FrameOutcome outcome;
  Tensor own_image;             // RAW / JPEG: [1, 3, H, W]
  ImageView image;              // what the detector sees: own_image, or a crop of a decoded batch
  Clock::duration jpeg_time{};  // SPEC §5.4: decode_us is 0 for JPEG, so it counts as detect
  bool failed = false;

  [[nodiscard]] const protocol::Frame& frame() const { return job->frame; }
  void fail(ErrorCode code, std::string detail) {
    failed = true;
    outcome.status = net::FrameOutcome::Status::kFailed;
    outcome.error = code;
    outcome.detail = std::move(detail);
  }
  // Runs one step of this frame. Whatever one peer's frame provokes (a FrameError, bad_alloc, a
  // codec library's error) fails that frame only, never the batch or the process.
  template <class Step>
  void attempt(Step&& step) {
    try {
      step();
    } catch (const FrameError& e) {
      fail(e.code(), e.what());
    } catch (const std::exception& e) {
      fail(ErrorCode::kInternal, std::string("frame refused: ") + e.what());
    }
  }
  // The detector's answer, checked here, at the boundary, against the wire's own rules (finite,
  // in range): a NaN from a model fails that frame, it never reaches encode().
  void answer(std::vector<protocol::Grasp>&& grasps) {
    if (grasps.size() > protocol::kMaxGrasps) grasps.resize(protocol::kMaxGrasps);
    protocol::Grasps checked;
    checked.grasps = std::move(grasps);
    if (const auto check = protocol::validate(protocol::Message{checked}); !check) {
      spdlog::error("detector output refused: {}", check.detail);
      return fail(ErrorCode::kInternal, "detector output refused: " + check.detail);
    }
    outcome.grasps.grasps = std::move(checked.grasps);
  }
};

Pipeline::Pipeline(batch::BatcherOptions batching, const std::map<std::uint64_t, Codec>& codecs,
                   GraspDetector& detector, metrics::ServerMetrics& metrics)
    : detector_(detector), metrics_(metrics) {
  for (const auto& [id, codec] : codecs) {
    if (codec.decoder != nullptr) decoders_.emplace(id, LatentDecoder(codec.model, *codec.decoder));
  }
  batcher_ = std::make_unique<batch::DynamicBatcher<Queued>>(
      batching, [this](std::vector<Queued>& b) { run_batch(b); },
      [](Queued&& queued) {
        net::FrameOutcome out;
        out.status = net::FrameOutcome::Status::kDropped;
        queued.done(std::move(out));
      },
      [](Queued&& queued) {
        net::FrameOutcome out;
        out.status = net::FrameOutcome::Status::kExpired;
        queued.done(std::move(out));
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
    for (const auto& [id, decoder] : decoders_) decoder.warm_up(w, h);
    Tensor image({1, 3, h, w});
    std::fill(image.data.begin(), image.data.end(), 0.5f);
    (void)detector_.detect(image);
  }
  return Clock::now() - t0;
}

void Pipeline::submit(net::FrameJob job, std::function<void(net::FrameOutcome)> done) {
  const auto key = job.session_id;
  batcher_->submit(key, Queued{std::move(job), std::move(done)});
}

void Pipeline::run_batch(std::vector<Queued>& batch) {
  const auto start = Clock::now();
  metrics_.batch_size.observe(static_cast<double>(batch.size()));
  std::vector<Item> items(batch.size());
  for (std::size_t i = 0; i < batch.size(); ++i) {
    const auto waited = start - batch[i].job.received;
    items[i].job = &batch[i].job;
    items[i].outcome.grasps.queue_us = micros(waited);
    metrics_.queue_seconds.observe(seconds(waited));
  }
  std::deque<LatentDecoder::Batch> decoded;  // the decoders' outputs the latents' images view
  decode_latents(items, decoded);
  decode_images(items);
  detect(items);
  for (std::size_t i = 0; i < batch.size(); ++i) batch[i].done(std::move(items[i].outcome));
}

// Latents of the same model and shape go through their decoder as one batch.
void Pipeline::decode_latents(std::vector<Item>& items, std::deque<LatentDecoder::Batch>& decoded) {
  std::map<std::tuple<std::uint64_t, int, int, int>, std::vector<Item*>> groups;
  for (auto& item : items) {
    const auto& f = item.frame();
    if (f.scheme != protocol::Scheme::kLatent) continue;
    const auto decoder = decoders_.find(item.job->model_id);
    if (decoder == decoders_.end()) {
      item.fail(ErrorCode::kUnsupportedScheme, "no decoder for this model");
      continue;
    }
    item.attempt([&] { check_latent_shape(f, decoder->second.model()); });
    if (!item.failed) groups[{item.job->model_id, f.channels, f.height, f.width}].push_back(&item);
  }
  for (const auto& [key, members] : groups) {
    std::vector<const protocol::Frame*> frames;
    for (const Item* item : members) frames.push_back(&item->frame());
    auto& batch = decoded.emplace_back();
    decoders_.at(std::get<0>(key)).decode(frames, batch);
    for (std::size_t k = 0; k < members.size(); ++k) {
      Item& item = *members[k];
      const auto& slot = batch.slots[k];
      item.outcome.grasps.decode_us = micros(slot.entropy_time);
      if (slot.reached_graph) {
        item.outcome.grasps.decode_us += micros(batch.graph_time);
        metrics_.decode_seconds.observe(item.outcome.grasps.decode_us * 1e-6);
      }
      if (slot.error) {
        item.fail(slot.error->code(), slot.error->what());
      } else {
        item.image = slot.image;
      }
    }
  }
}

void Pipeline::decode_images(std::vector<Item>& items) {
  for (auto& item : items) {
    const auto& f = item.frame();
    if (item.failed || f.scheme == protocol::Scheme::kLatent) continue;
    item.attempt([&] {
      if (f.scheme == protocol::Scheme::kRaw) {
        item.own_image = raw_image(f);
      } else {
        const auto t0 = Clock::now();
        item.own_image = jpeg_image(f);
        item.jpeg_time = Clock::now() - t0;
      }
      item.image = ImageView{&item.own_image, 0, item.own_image.shape[2], item.own_image.shape[3]};
    });
  }
}

// Detection, batched by image size; the batch is the decoder's output itself when it can be.
void Pipeline::detect(std::vector<Item>& items) {
  std::map<std::pair<std::int64_t, std::int64_t>, std::vector<Item*>> groups;
  for (auto& item : items) {
    if (!item.failed) groups[{item.image.height, item.image.width}].push_back(&item);
  }
  for (const auto& [size, members] : groups) {
    std::vector<ImageView> views;
    for (const Item* item : members) views.push_back(item->image);
    const auto t0 = Clock::now();
    try {
      const ImageBatch images(views);
      auto grasps = detector_.detect(images.tensor());
      if (grasps.size() != members.size()) throw std::runtime_error("detector lost images");
      for (std::size_t k = 0; k < members.size(); ++k) members[k]->answer(std::move(grasps[k]));
    } catch (const std::exception& e) {
      spdlog::error("detector failed on a batch of {}: {}", members.size(), e.what());
      for (Item* item : members) item->fail(ErrorCode::kInternal, e.what());
    }
    const auto took = Clock::now() - t0;
    for (Item* item : members) {
      item->outcome.grasps.detect_us = micros(took + item->jpeg_time);
      metrics_.detect_seconds.observe(seconds(took + item->jpeg_time));
    }
  }
}

}  // namespace edgegrasp::server::infer
