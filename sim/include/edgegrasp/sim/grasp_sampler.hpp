#pragma once
// Analytic antipodal grasps for object footprints, filtered against the other objects.
#include <span>
#include <vector>

#include "edgegrasp/sim/rng.hpp"
#include "edgegrasp/sim/scene.hpp"

namespace edgegrasp::sim {

// Grasps of objects[index]: chords along each edge normal of its parts whose two contact normals
// lie within the friction cone of the closing line (antipodal), that fit the gripper, whose plates
// touch no object (its own included) and whose rectangle overlaps no other object, and whose
// corners lie inside the image. At most config.max_grasps_per_object, spread in position/angle.
std::vector<GraspRect> sample_grasps(std::span<const SceneObject> objects, std::size_t index,
                                     const SceneConfig& config, Rng& rng);

}  // namespace edgegrasp::sim
