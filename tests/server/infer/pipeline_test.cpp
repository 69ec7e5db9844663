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
  }
  std::unique_ptr<ei::Pipeline> make(edgegrasp::server::batch::BatcherOptions b = {}) {
    return std::make_unique<ei::Pipeline>(b, codecs_, detector_, metrics_);
  }
  std::uint64_t model_id_ = 0;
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

// Warm-up runs every decoder and the detector once per size before any frame.
TEST_F(PipelineTest, WarmUp_RunsTheDetectorOncePerSize) {
  auto p = make();
  const std::pair<int, int> sizes[] = {{37, 29}, {64, 48}};
  const auto took = p->warm_up(sizes);
  EXPECT_GT(took.count(), 0.0);
  EXPECT_EQ(detector_.calls_.load(), 2);
}
