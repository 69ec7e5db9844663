#pragma once
// Random object footprints (as seen from above) for the scene generator.
#include "edgegrasp/sim/rng.hpp"
#include "edgegrasp/sim/scene.hpp"

namespace edgegrasp::sim {

// A random object of the given kind centred at `centre`, sized so that it stays graspable by a
// gripper opening `max_opening` in at least one direction.
SceneObject make_object(ShapeKind kind, Vec2 centre, double max_opening, Rng& rng);

}  // namespace edgegrasp::sim
