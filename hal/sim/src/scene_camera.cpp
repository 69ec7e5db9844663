#include "edgegrasp/hal/sim/scene_camera.hpp"

#include <algorithm>

namespace edgegrasp::hal::sim {

SceneCamera::SceneCamera(::edgegrasp::sim::SceneConfig config, uint64_t base_seed,
                         const Clock& clock)
    : config_(config), base_seed_(base_seed), clock_(clock) {
  scene_ = ::edgegrasp::sim::generate_scene(config_, base_seed_);  // validates the config up front
}

CameraFormat SceneCamera::format() const {
  return CameraFormat{static_cast<uint32_t>(config_.width), static_cast<uint32_t>(config_.height)};
}

CameraResult SceneCamera::capture(std::span<uint8_t> rgb, FrameInfo& info) {
  const CameraFormat fmt = format();
  if (rgb.size() < fmt.frame_bytes()) return CameraResult::kBufferTooSmall;
  if (sequence_ > 0) scene_ = ::edgegrasp::sim::generate_scene(config_, base_seed_ + sequence_);
  if (scene_.image.rgb.size() != fmt.frame_bytes()) return CameraResult::kFormatError;
  std::copy(scene_.image.rgb.begin(), scene_.image.rgb.end(), rgb.begin());
  info.width = fmt.width;
  info.height = fmt.height;
  info.sequence = sequence_++;
  info.timestamp = clock_.now();
  return CameraResult::kOk;
}

}  // namespace edgegrasp::hal::sim
