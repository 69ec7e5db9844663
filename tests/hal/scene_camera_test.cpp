#include "edgegrasp/hal/sim/scene_camera.hpp"

#include <gtest/gtest.h>

#include <stdexcept>
#include <vector>

namespace edgegrasp::hal::sim {
namespace {

using namespace std::chrono_literals;

TEST(SceneCamera, Capture_DeterministicFramesWithGroundTruth) {
  VirtualClock clock;
  ::edgegrasp::sim::SceneConfig config;
  config.width = 64;
  config.height = 64;
  SceneCamera a(config, 7, clock);
  SceneCamera b(config, 7, clock);
  ASSERT_EQ(a.format().frame_bytes(), 64U * 64U * 3U);
  std::vector<uint8_t> fa(a.format().frame_bytes());
  std::vector<uint8_t> fb(fa.size());
  FrameInfo ia;
  FrameInfo ib;
  ASSERT_EQ(a.capture(fa, ia), CameraResult::kOk);
  ASSERT_EQ(b.capture(fb, ib), CameraResult::kOk);
  EXPECT_EQ(fa, fb) << "same seed, same frame";
  EXPECT_FALSE(a.last_scene().objects.empty());
  const std::vector<uint8_t> first = fa;
  clock.advance(40ms);
  ASSERT_EQ(a.capture(fa, ia), CameraResult::kOk);
  EXPECT_EQ(ia.sequence, 1U);
  EXPECT_EQ(ia.timestamp - ib.timestamp, 40ms);
  EXPECT_NE(fa, first) << "the next frame is the next seed's scene";
  std::vector<uint8_t> small(10);
  EXPECT_EQ(a.capture(small, ia), CameraResult::kBufferTooSmall);
}

TEST(SceneCamera, Construct_BadConfigThrows) {
  VirtualClock clock;
  ::edgegrasp::sim::SceneConfig config;
  config.width = 0;
  EXPECT_THROW(SceneCamera(config, 1, clock), std::invalid_argument);
}

}  // namespace
}  // namespace edgegrasp::hal::sim
