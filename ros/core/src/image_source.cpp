#include "edgegrasp/ros_core/image_source.hpp"

#include "edgegrasp/hal/clock.hpp"
#include "edgegrasp/hal/sim/file_camera.hpp"
#include "edgegrasp/hal/sim/scene_camera.hpp"

namespace edgegrasp::ros_core {

namespace {

class HalSource final : public ImageSource {
 public:
  explicit HalSource(std::unique_ptr<hal::Camera> camera) : camera_(std::move(camera)) {}
  int width() const override { return static_cast<int>(camera_->format().width); }
  int height() const override { return static_cast<int>(camera_->format().height); }
  ImageResult next(std::vector<std::uint8_t>& rgb, std::uint64_t& sequence) override {
    rgb.resize(camera_->format().frame_bytes());
    hal::FrameInfo info;
    switch (camera_->capture(rgb, info)) {
      case hal::CameraResult::kOk:
        sequence = info.sequence;
        return ImageResult::kOk;
      case hal::CameraResult::kEndOfStream:
        return ImageResult::kEnd;
      case hal::CameraResult::kTimeout:
      case hal::CameraResult::kFormatError:
        return ImageResult::kSkipped;
      default:
        return ImageResult::kFailed;
    }
  }
  // The cameras keep a reference to the clock: it lives here, before the camera is made.
  static inline const hal::SteadyClock clock{};

 private:
  std::unique_ptr<hal::Camera> camera_;
};

}  // namespace

std::unique_ptr<ImageSource> ImageSource::open(const ImageSourceConfig& config,
                                               std::string& error) {
  if (config.source == "synthetic") {
    edgegrasp::sim::SceneConfig sc;
    sc.width = config.width;
    sc.height = config.height;
    if (!edgegrasp::sim::parse_object_range(config.objects, sc)) {
      error = "objects wants A-B (e.g. 1-3), got '" + config.objects + "'";
      return nullptr;
    }
    try {
      return std::make_unique<HalSource>(
          std::make_unique<hal::sim::SceneCamera>(sc, config.seed, HalSource::clock));
    } catch (const std::exception& e) {
      error = e.what();
      return nullptr;
    }
  }
  auto cam = hal::sim::FileCamera::open(config.source, HalSource::clock, config.loop, error);
  if (!cam) return nullptr;
  return std::make_unique<HalSource>(std::move(cam));
}

}  // namespace edgegrasp::ros_core
