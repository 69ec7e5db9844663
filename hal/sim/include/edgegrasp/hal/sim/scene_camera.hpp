#pragma once
// A camera that renders synthetic table-top scenes (edgegrasp::scenes): frame n is the scene of
// seed base_seed + n, so a run is reproducible and the ground-truth grasps of the frame just
// captured are available for end-to-end checks.
#include <cstdint>

#include "edgegrasp/hal/camera.hpp"
#include "edgegrasp/hal/clock.hpp"
#include "edgegrasp/sim/scene.hpp"

namespace edgegrasp::hal::sim {

class SceneCamera final : public Camera {
 public:
  /// Throws std::invalid_argument (from the generator) for a config that cannot make scenes.
  SceneCamera(::edgegrasp::sim::SceneConfig config, uint64_t base_seed, const Clock& clock);

  CameraFormat format() const override;
  CameraResult capture(std::span<uint8_t> rgb, FrameInfo& info) override;
  /// The scene behind the last captured frame (objects, mask, ground-truth grasps).
  const ::edgegrasp::sim::Scene& last_scene() const { return scene_; }

 private:
  ::edgegrasp::sim::SceneConfig config_;
  uint64_t base_seed_;
  const Clock& clock_;
  uint64_t sequence_ = 0;
  ::edgegrasp::sim::Scene scene_;
};

}  // namespace edgegrasp::hal::sim
