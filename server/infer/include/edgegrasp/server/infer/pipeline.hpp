#pragma once
// The frame processor the server runs: dynamic batcher -> images (LatentDecoder for LATENT,
// imdecode for JPEG, RAW as is) -> grasp detector -> outcomes back to the sessions. Inference
// runs on the batcher's worker threads, never on the I/O threads.
#include <chrono>
#include <deque>
#include <map>
#include <memory>
#include <span>
#include <utility>

#include "edgegrasp/server/batch/dynamic_batcher.hpp"
#include "edgegrasp/server/infer/backend.hpp"
#include "edgegrasp/server/infer/codec_model.hpp"
#include "edgegrasp/server/infer/grasp_detector.hpp"
#include "edgegrasp/server/infer/latent_decoder.hpp"
#include "edgegrasp/server/metrics/server_metrics.hpp"
#include "edgegrasp/server/net/frame_processor.hpp"

namespace edgegrasp::server::infer {

// One codec operating point: the edge model file's tables and the backend holding its decoder.
struct Codec {
  CodecModel model;
  Backend* decoder = nullptr;  // holds Graph::kDecoder
};

class Pipeline final : public net::FrameProcessor {
 public:
  // `codecs` by model id (may be empty: then LATENT frames fail with unsupported_scheme). All
  // references must outlive the pipeline.
  Pipeline(batch::BatcherOptions batching, const std::map<std::uint64_t, Codec>& codecs,
           GraspDetector& detector, metrics::ServerMetrics& metrics);
  ~Pipeline() override;

  void submit(net::FrameJob job, std::function<void(net::FrameOutcome)> done) override;
  // Runs every codec's decoder and the detector once per (width, height) image size, on the
  // calling thread, before any frame: the first inference at a shape allocates and picks kernels.
  // Returns the time it took; throws what a backend throws (a model that cannot run at start).
  std::chrono::duration<double> warm_up(std::span<const std::pair<int, int>> sizes);
  void stop();  // runs what is queued, then stops the workers

 private:
  struct Queued {  // a job waiting in the batcher, with the session's completion
    net::FrameJob job;
    std::function<void(net::FrameOutcome)> done;
  };
  struct Item;  // one frame's progress through a batch
  void run_batch(std::vector<Queued>& batch);
  void decode_latents(std::vector<Item>& items, std::deque<LatentDecoder::Batch>& decoded);
  static void decode_images(std::vector<Item>& items);
  void detect(std::vector<Item>& items);

  std::map<std::uint64_t, LatentDecoder> decoders_;  // the codecs that have a decoder
  GraspDetector& detector_;
  metrics::ServerMetrics& metrics_;
  std::unique_ptr<batch::DynamicBatcher<Queued>> batcher_;
};

}  // namespace edgegrasp::server::infer
