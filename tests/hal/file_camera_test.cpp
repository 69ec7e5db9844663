#include "edgegrasp/hal/sim/file_camera.hpp"

#include <gtest/gtest.h>

#include <fstream>

#include "edgegrasp/hal/sim/ppm_image.hpp"

namespace edgegrasp::hal::sim {
namespace {

using namespace std::chrono_literals;

class FileCameraTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ =
        std::filesystem::temp_directory_path() /
        ("edgegrasp_filecam_" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) +
         "_" + ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  void write(const std::string& name, const std::vector<uint8_t>& data) {
    std::ofstream out(dir_ / name, std::ios::binary);
    out.write(reinterpret_cast<const char*>(data.data()),
              static_cast<std::streamsize>(data.size()));
  }
  std::filesystem::path dir_;
};

TEST_F(FileCameraTest, Capture_PlaysFolderInNameOrderThenEnds) {
  write("b.ppm", encode_ppm(1, 1, std::vector<uint8_t>{2, 2, 2}));
  write("a.ppm", encode_ppm(1, 1, std::vector<uint8_t>{1, 1, 1}));
  write("notes.txt", {'x'});
  VirtualClock clock;
  std::string err;
  auto cam = FileCamera::open(dir_, clock, false, err);
  ASSERT_NE(cam, nullptr) << err;
  EXPECT_EQ(cam->format().frame_bytes(), 3U);
  std::vector<uint8_t> rgb(3);
  FrameInfo info;
  ASSERT_EQ(cam->capture(rgb, info), CameraResult::kOk);
  EXPECT_EQ(rgb[0], 1);
  EXPECT_EQ(info.sequence, 0U);
  const TimePoint t0 = info.timestamp;
  clock.advance(33ms);
  ASSERT_EQ(cam->capture(rgb, info), CameraResult::kOk);
  EXPECT_EQ(rgb[0], 2);
  EXPECT_EQ(info.sequence, 1U);
  EXPECT_EQ(info.timestamp - t0, 33ms);
  EXPECT_EQ(cam->capture(rgb, info), CameraResult::kEndOfStream);
}

TEST_F(FileCameraTest, Capture_LoopsWhenAsked) {
  write("a.ppm", encode_ppm(1, 1, std::vector<uint8_t>{7, 7, 7}));
  VirtualClock clock;
  std::string err;
  auto cam = FileCamera::open(dir_ / "a.ppm", clock, true, err);
  ASSERT_NE(cam, nullptr) << err;
  std::vector<uint8_t> rgb(3);
  FrameInfo info;
  for (int i = 0; i < 3; ++i) ASSERT_EQ(cam->capture(rgb, info), CameraResult::kOk);
  EXPECT_EQ(info.sequence, 2U);
}

TEST_F(FileCameraTest, Capture_SmallBufferAndCorruptFileAreReported) {
  write("a.ppm", encode_ppm(2, 1, std::vector<uint8_t>{1, 1, 1, 2, 2, 2}));
  write("b.ppm", {'P', '6', '\n', '2'});
  write("c.ppm", encode_ppm(1, 1, std::vector<uint8_t>{3, 3, 3}));
  VirtualClock clock;
  std::string err;
  auto cam = FileCamera::open(dir_, clock, false, err);
  ASSERT_NE(cam, nullptr) << err;
  std::vector<uint8_t> small(5);
  FrameInfo info;
  EXPECT_EQ(cam->capture(small, info), CameraResult::kBufferTooSmall);
  std::vector<uint8_t> rgb(6);
  EXPECT_EQ(cam->capture(rgb, info), CameraResult::kOk);
  EXPECT_EQ(cam->capture(rgb, info), CameraResult::kFormatError);
  EXPECT_NE(cam->last_error().find("b.ppm"), std::string::npos);
  EXPECT_EQ(cam->capture(rgb, info), CameraResult::kFormatError) << "size differs from first";
  EXPECT_EQ(cam->capture(rgb, info), CameraResult::kEndOfStream);
}

TEST_F(FileCameraTest, Open_EmptyFolderFails) {
  VirtualClock clock;
  std::string err;
  EXPECT_EQ(FileCamera::open(dir_, clock, false, err), nullptr);
  EXPECT_NE(err.find("no .ppm"), std::string::npos);
}

}  // namespace
}  // namespace edgegrasp::hal::sim
