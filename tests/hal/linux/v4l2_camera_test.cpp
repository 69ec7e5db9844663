#include "edgegrasp/hal/linux/v4l2_camera.hpp"

#include <gtest/gtest.h>

#include <cstdlib>
#include <vector>

namespace edgegrasp::hal::linuxhal {
namespace {

const char* device() {
  return std::getenv("EDGEGRASP_V4L2_DEVICE");
}

TEST(V4l2Camera, Open_MissingDeviceHasClearError) {
  SteadyClock clock;
  std::string err;
  EXPECT_EQ(V4l2Camera::open("/dev/no-such-video", {}, clock, err), nullptr);
  EXPECT_NE(err.find("/dev/no-such-video"), std::string::npos) << err;
  EXPECT_EQ(V4l2Camera::open("/dev/null", {}, clock, err), nullptr);
  EXPECT_NE(err.find("not a V4L2 device"), std::string::npos) << err;
}

// Against vivid (the kernel's virtual capture driver) in the HIL VM: frames arrive in order with
// increasing monotonic timestamps, and the test pattern is not a blank image.
TEST(V4l2Camera, Device_StreamsRgbFrames) {
  if (device() == nullptr)
    GTEST_SKIP() << "set EDGEGRASP_V4L2_DEVICE (run by tests/hil with vivid)";
  SteadyClock clock;
  std::string err;
  V4l2Options options;
  options.width = 320;
  options.height = 240;
  options.timeout_ms = 5000;
  auto cam = V4l2Camera::open(device(), options, clock, err);
  ASSERT_NE(cam, nullptr) << err;
  const CameraFormat fmt = cam->format();
  EXPECT_GT(fmt.width, 0U);
  std::vector<uint8_t> rgb(fmt.frame_bytes());
  FrameInfo prev;
  for (int i = 0; i < 5; ++i) {
    FrameInfo info;
    ASSERT_EQ(cam->capture(rgb, info), CameraResult::kOk) << cam->last_error();
    EXPECT_EQ(info.width, fmt.width);
    if (i > 0) {
      EXPECT_GT(info.sequence, prev.sequence);
      EXPECT_GT(info.timestamp, prev.timestamp);
    }
    prev = info;
  }
  uint8_t lo = 255;
  uint8_t hi = 0;
  for (uint8_t v : rgb) {
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  EXPECT_GT(hi - lo, 100) << "vivid's colour bars span the range";
  std::vector<uint8_t> small(10);
  FrameInfo info;
  EXPECT_EQ(cam->capture(small, info), CameraResult::kBufferTooSmall);
  std::printf("v4l2: driver %s, %ux%u, %s\n", cam->driver_name().c_str(), fmt.width, fmt.height,
              cam->pixel_format() == V4l2Camera::PixelFormat::kYuyv ? "YUYV" : "MJPEG");
}

}  // namespace
}  // namespace edgegrasp::hal::linuxhal
