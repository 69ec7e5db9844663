#pragma once
// Synthetic table-top scenes with analytic ground-truth grasps: the training data of the grasp
// detector and the demo's synthetic camera. Deterministic: the same config and seed give the same
// scene (random numbers come from our own Rng, not from <random> distributions).
#include <cstdint>
#include <span>
#include <string_view>
#include <vector>

#include "edgegrasp/sim/geometry.hpp"
#include "edgegrasp/sim/grasp_rect.hpp"
#include "edgegrasp/sim/image.hpp"

namespace edgegrasp::sim {

enum class ShapeKind { kBox, kCylinder, kBar, kLShape, kPolygon };
std::string_view to_string(ShapeKind kind);

struct SceneObject {
  int id = 0;  // 1-based, equals its value in the label image
  ShapeKind kind = ShapeKind::kBox;
  std::vector<ConvexPolygon> parts;  // the footprint seen from above, a union of convex parts
  std::array<std::uint8_t, 3> colour{};
};

struct SceneConfig {
  int width = 320;
  int height = 240;
  int min_objects = 1;
  int max_objects = 5;
  double plate_px = 12.0;        // gripper plate size (rectangle height)
  double max_opening_px = 90.0;  // widest opening the gripper can make
  double margin_px = 3.0;        // clearance added on each side of the object's chord
  double friction_cone_deg = 12.0;
  int max_grasps_per_object = 10;
  // Optional natural-image table textures (e.g. photos loaded by the CLI); one is cropped and
  // tiled per scene when non-empty, else a procedural texture is drawn.
  std::span<const RgbImage> table_textures;
};

struct Scene {
  RgbImage image;
  LabelImage mask;  // the visible object per pixel
  std::vector<SceneObject> objects;
  std::vector<GraspRect> grasps;  // grouped by object, ids in object order
};

// Throws std::invalid_argument for a config that cannot produce a scene (sizes, object counts).
Scene generate_scene(const SceneConfig& config, std::uint64_t seed);

// "A-B" (or "N") objects per scene, the tools' --objects, into config.min/max_objects. False,
// config untouched, unless both are whole numbers and nothing else is in the text.
bool parse_object_range(std::string_view text, SceneConfig& config);

}  // namespace edgegrasp::sim
