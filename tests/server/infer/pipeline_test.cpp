// The frame processor with a real decoder backend (tiny graph) and a recording fake detector.
#include "edgegrasp/server/infer/pipeline.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include <fstream>
#include <future>
#include <iterator>
#include <mutex>

namespace ei = edgegrasp::server::infer;
namespace en = edgegrasp::server::net;
namespace ep = edgegrasp::protocol;
using namespace std::chrono_literals;

namespace {

const std::string kGolden = std::string(EDGEGRASP_SOURCE_DIR) + "/models/golden/";
const std::string kV2 = std::string(EDGEGRASP_SOURCE_DIR) + "/tests/data/codec_v2/";

// One grasp per image: cx = W, cy = H, height = batch size; optionally blocks until released.
class RecordingDetector : public ei::GraspDetector {
 public:
  std::vector<std::vector<ep::Grasp>> detect(const ei::Tensor& images) override {
    if (gated_) open_.wait();
    std::vector<std::vector<ep::Grasp>> out(static_cast<std::size_t>(images.shape[0]));
    for (auto& g : out) {
      ep::Grasp grasp;
      grasp.cx = static_cast<float>(images.shape[3]);
      grasp.cy = static_cast<float>(images.shape[2]);
      grasp.height = static_cast<float>(images.shape[0]);  // a valid field to carry it
      if (nan_once_.exchange(false)) grasp.angle = std::nanf("");
      g.push_back(grasp);
    }
    ++calls_;
    return out;
  }
  void gate() { gated_ = true; }
  void nan_once() { nan_once_ = true; }  // the next image's grasp has a NaN angle
  void release() { gate_.set_value(); }
  std::atomic<int> calls_{0};

 private:
  bool gated_ = false;
  std::atomic<bool> nan_once_{false};
  std::promise<void> gate_;
  std::shared_future<void> open_ = gate_.get_future().share();
};

struct Outcomes {
  std::mutex mutex;
  std::map<std::uint32_t, en::FrameOutcome> by_seq;
  std::condition_variable cv;
  std::function<void(en::FrameOutcome)> sink(std::uint32_t seq) {
    return [this, seq](en::FrameOutcome o) {
      const std::lock_guard lock(mutex);
      by_seq[seq] = std::move(o);
      cv.notify_all();
    };
  }
  void wait_for(std::size_t n) {
    std::unique_lock lock(mutex);
    ASSERT_TRUE(cv.wait_for(lock, 20s, [&] { return by_seq.size() >= n; }));
  }
};

std::vector<std::uint8_t> read_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

en::FrameJob golden_latent(std::uint64_t session, std::uint32_t seq, std::uint64_t model) {
  en::FrameJob w;
  w.session_id = session;
  w.device = "robot-" + std::to_string(session);
  w.seq = seq;
  w.model_id = model;
  w.frame.scheme = ep::Scheme::kLatent;
  w.frame.channels = 64;
  w.frame.height = 4;
  w.frame.width = 5;
  w.frame.image_height = 29;
  w.frame.image_width = 37;
  w.frame.scale = 0.0423f;
  w.frame.data = read_bytes(kGolden + "tiny_29x37.rans");
  w.received = en::Clock::now();
  return w;
}

// A v2 robot's frame: the Python pipeline's whole v2 FRAME data of a 64 x 64 image
// (tests/data/codec_v2/a_64x64.frame.bin, for bundle.egc).
en::FrameJob golden_latent_v2(std::uint64_t session, std::uint32_t seq, std::uint64_t model) {
  auto w = golden_latent(session, seq, model);
  w.frame.height = w.frame.width = 8;
  w.frame.image_height = w.frame.image_width = 64;
  w.frame.data = read_bytes(kV2 + "a_64x64.frame.bin");
  return w;
}

en::FrameJob raw(std::uint64_t session, std::uint32_t seq) {
  en::FrameJob w;
  w.session_id = session;
  w.device = "robot-" + std::to_string(session);
  w.seq = seq;
  w.frame.scheme = ep::Scheme::kRaw;
  w.frame.channels = 3;
  w.frame.height = w.frame.image_height = 6;
  w.frame.width = w.frame.image_width = 10;
  w.frame.data.assign(180, 50);
  w.received = en::Clock::now();
  return w;
}

class PipelineTest : public ::testing::Test {
 protected:
  PipelineTest() {
    auto model = ei::load_codec_model(kGolden + "random_model.egm");
    model_id_ = model.model_id;
    ei::BackendOptions o;
    o.kind = EDGEGRASP_HAS_TORCH ? "torch" : "opencv";
    o.graphs[0].path = std::string(EDGEGRASP_TINY_MODELS) + "/tiny_decoder" +
                       (EDGEGRASP_HAS_TORCH ? ".pt" : ".onnx");
    o.threads = 1;
    backend_ = ei::make_backend(o);
    codecs_.emplace(model_id_, ei::Codec{std::move(model), backend_.get()});
    // A v2 codec beside it: the golden bundle (models/FORMAT.md §5), decoded by the same tiny
    // graph (C = 64, f = 8 as well: these tests check the path, not the picture).
    auto v2 = ei::load_codec_model(kV2 + "bundle.egc");
    v2_id_ = v2.model_id;
    codecs_.emplace(v2_id_, ei::Codec{std::move(v2), backend_.get()});
  }
  std::unique_ptr<ei::Pipeline> make(edgegrasp::server::batch::BatcherOptions b = {}) {
    return std::make_unique<ei::Pipeline>(b, codecs_, detector_, metrics_);
  }
  std::uint64_t model_id_ = 0, v2_id_ = 0;
  std::unique_ptr<ei::Backend> backend_;
  std::map<std::uint64_t, ei::Codec> codecs_;
  RecordingDetector detector_;
  edgegrasp::server::metrics::ServerMetrics metrics_;
  Outcomes outcomes_;
};

}  // namespace

TEST_F(PipelineTest, Latent_DecodedCroppedToImageSizeAndDetected) {
  auto p = make();
  p->submit(golden_latent(1, 5, model_id_), outcomes_.sink(5));
  outcomes_.wait_for(1);
  const auto& o = outcomes_.by_seq[5];
  ASSERT_EQ(o.status, en::FrameOutcome::Status::kDone) << o.detail;
  ASSERT_EQ(o.grasps.grasps.size(), 1U);
  EXPECT_EQ(o.grasps.grasps[0].cx, 37.0f);  // the crop, not the decoder's 40 x 32
  EXPECT_EQ(o.grasps.grasps[0].cy, 29.0f);
  EXPECT_GT(o.grasps.decode_us, 0U);
  EXPECT_EQ(metrics_.decode_seconds.snapshot().count, 1U);
  EXPECT_EQ(metrics_.detect_seconds.snapshot().count, 1U);
}

TEST_F(PipelineTest, Latent_CorruptStreamFailsWithBadField) {
  auto p = make();
  auto w = golden_latent(1, 1, model_id_);
  w.frame.data[w.frame.data.size() / 2] ^= 0x5A;
  p->submit(std::move(w), outcomes_.sink(1));
  outcomes_.wait_for(1);
  EXPECT_EQ(outcomes_.by_seq[1].status, en::FrameOutcome::Status::kFailed);
  EXPECT_EQ(outcomes_.by_seq[1].error, ep::ErrorCode::kBadField);
  EXPECT_EQ(detector_.calls_.load(), 0);
}

// Given a v1 and a v2 codec held together, when a robot of each sends a frame into one batch,
// then each is decoded with its own model's layout (both images reach the detector at their own
// sizes) and decode_us covers the hyper path too.
TEST_F(PipelineTest, LatentV1AndV2_EachDecodedWithItsModelsLayoutInOneBatch) {
  detector_.gate();
  auto p = make({8, 200ms, 1});
  p->submit(raw(9, 1), outcomes_.sink(1));  // occupies the worker so the next two batch up
  while (metrics_.batch_size.snapshot().count < 1) std::this_thread::sleep_for(1ms);
  p->submit(golden_latent(1, 2, model_id_), outcomes_.sink(2));
  p->submit(golden_latent_v2(2, 3, v2_id_), outcomes_.sink(3));
  detector_.release();
  outcomes_.wait_for(3);
  const auto& v1 = outcomes_.by_seq[2];
  const auto& v2 = outcomes_.by_seq[3];
  ASSERT_EQ(v1.status, en::FrameOutcome::Status::kDone) << v1.detail;
  ASSERT_EQ(v2.status, en::FrameOutcome::Status::kDone) << v2.detail;
  EXPECT_EQ(v1.grasps.grasps[0].cx, 37.0f);
  EXPECT_EQ(v2.grasps.grasps[0].cx, 64.0f);
  EXPECT_EQ(v2.grasps.grasps[0].cy, 64.0f);
  EXPECT_GT(v2.grasps.decode_us, 0U);
  EXPECT_EQ(metrics_.batch_size.snapshot().count, 2U);
}

// Given a v2 codec, a corrupt v2 stream fails its frame with bad_field and the decoder's reason;
// a v1 bitstream under the v2 id and a v2 stream under the v1 id are refused the same way (the
// layout follows the model HELLO named); the next good frames are served.
TEST_F(PipelineTest, LatentV2_CorruptOrWrongLayoutFailsWithBadField) {
  auto p = make();
  auto corrupt = golden_latent_v2(1, 1, v2_id_);
  corrupt.frame.data[0] = 3;  // stream_version
  p->submit(std::move(corrupt), outcomes_.sink(1));
  outcomes_.wait_for(1);
  auto v1_under_v2 = golden_latent(2, 2, v2_id_);
  p->submit(std::move(v1_under_v2), outcomes_.sink(2));
  outcomes_.wait_for(2);
  auto v2_under_v1 = golden_latent_v2(3, 3, model_id_);
  p->submit(std::move(v2_under_v1), outcomes_.sink(3));
  outcomes_.wait_for(3);
  for (const std::uint32_t s : {1U, 2U, 3U}) {
    EXPECT_EQ(outcomes_.by_seq[s].status, en::FrameOutcome::Status::kFailed) << s;
    EXPECT_EQ(outcomes_.by_seq[s].error, ep::ErrorCode::kBadField) << s;
  }
  EXPECT_NE(outcomes_.by_seq[1].detail.find("stream_version"), std::string::npos)
      << outcomes_.by_seq[1].detail;
  EXPECT_EQ(detector_.calls_.load(), 0);
  p->submit(golden_latent_v2(1, 4, v2_id_), outcomes_.sink(4));
  p->submit(golden_latent(2, 5, model_id_), outcomes_.sink(5));
  outcomes_.wait_for(5);
  EXPECT_EQ(outcomes_.by_seq[4].status, en::FrameOutcome::Status::kDone)
      << outcomes_.by_seq[4].detail;
  EXPECT_EQ(outcomes_.by_seq[5].status, en::FrameOutcome::Status::kDone)
      << outcomes_.by_seq[5].detail;
}

TEST_F(PipelineTest, Latent_UnknownModelIsUnsupportedScheme) {
  auto p = make();
  p->submit(golden_latent(1, 1, 42), outcomes_.sink(1));
  outcomes_.wait_for(1);
  EXPECT_EQ(outcomes_.by_seq[1].error, ep::ErrorCode::kUnsupportedScheme);
}

TEST_F(PipelineTest, Raw_GoesStraightToTheDetector) {
  auto p = make();
  p->submit(raw(1, 1), outcomes_.sink(1));
  outcomes_.wait_for(1);
  const auto& o = outcomes_.by_seq[1];
  ASSERT_EQ(o.status, en::FrameOutcome::Status::kDone);
  EXPECT_EQ(o.grasps.grasps[0].cx, 10.0f);
  EXPECT_EQ(o.grasps.decode_us, 0U);
}

// Given a busy worker, when one robot sends three frames, the middle one is dropped; frames of
// three robots waiting together run as one batch.
TEST_F(PipelineTest, Batching_LatestWinsAndBatchesAcrossRobots) {
  detector_.gate();
  auto p = make({8, 200ms, 1});
  p->submit(raw(9, 1), outcomes_.sink(1));  // occupies the worker
  while (metrics_.batch_size.snapshot().count < 1) std::this_thread::sleep_for(1ms);
  p->submit(raw(1, 2), outcomes_.sink(2));
  p->submit(raw(1, 3), outcomes_.sink(3));  // drops 2
  p->submit(raw(2, 4), outcomes_.sink(4));
  p->submit(raw(3, 5), outcomes_.sink(5));
  detector_.release();
  outcomes_.wait_for(5);
  EXPECT_EQ(outcomes_.by_seq[2].status, en::FrameOutcome::Status::kDropped);
  for (const std::uint32_t s : {3U, 4U, 5U}) {
    ASSERT_EQ(outcomes_.by_seq[s].status, en::FrameOutcome::Status::kDone) << s;
    EXPECT_EQ(outcomes_.by_seq[s].grasps.grasps[0].height, 3.0f) << "frame " << s << " not batched";
  }
  EXPECT_EQ(metrics_.batch_size.snapshot().count, 2U);
}

// Given a detector that returns a NaN, then that frame fails with internal (the answer is
// checked at the boundary, never handed to the wire encoder) and the next frame is served.
TEST_F(PipelineTest, DetectorNaN_FrameFailsInternalAndTheNextIsServed) {
  detector_.nan_once();
  auto p = make();
  p->submit(raw(1, 1), outcomes_.sink(1));
  outcomes_.wait_for(1);
  EXPECT_EQ(outcomes_.by_seq[1].status, en::FrameOutcome::Status::kFailed);
  EXPECT_EQ(outcomes_.by_seq[1].error, ep::ErrorCode::kInternal);
  EXPECT_NE(outcomes_.by_seq[1].detail.find("non-finite"), std::string::npos)
      << outcomes_.by_seq[1].detail;
  p->submit(raw(1, 2), outcomes_.sink(2));
  outcomes_.wait_for(2);
  EXPECT_EQ(outcomes_.by_seq[2].status, en::FrameOutcome::Status::kDone);
}

// Given a worker busy past the staleness deadline, a frame that waited longer comes back
// expired, unrun.
TEST_F(PipelineTest, Staleness_FrameOlderThanMaxQueueComesBackExpired) {
  detector_.gate();
  edgegrasp::server::batch::BatcherOptions o{8, 0ms, 1};
  o.max_queue = 300ms;
  auto p = make(o);
  p->submit(raw(9, 1), outcomes_.sink(1));  // occupies the worker
  while (metrics_.batch_size.snapshot().count < 1) std::this_thread::sleep_for(1ms);
  p->submit(raw(1, 2), outcomes_.sink(2));
  std::this_thread::sleep_for(800ms);
  detector_.release();
  outcomes_.wait_for(2);
  EXPECT_EQ(outcomes_.by_seq[1].status, en::FrameOutcome::Status::kDone);
  EXPECT_EQ(outcomes_.by_seq[2].status, en::FrameOutcome::Status::kExpired);
  EXPECT_EQ(detector_.calls_.load(), 1);
}

// Warm-up runs every decoder (v2: planning its hyper path for the size) and the detector once
// per size before any frame.
TEST_F(PipelineTest, WarmUp_RunsTheDetectorOncePerSize) {
  auto p = make();
  const std::pair<int, int> sizes[] = {{37, 29}, {64, 48}};
  const auto took = p->warm_up(sizes);
  EXPECT_GT(took.count(), 0.0);
  EXPECT_EQ(detector_.calls_.load(), 2);
}
