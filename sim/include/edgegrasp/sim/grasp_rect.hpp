#pragma once
// A parallel-plate grasp as an oriented rectangle, the Cornell dataset's representation.
#include <array>

#include "edgegrasp/sim/geometry.hpp"

namespace edgegrasp::sim {

struct GraspRect {
  Vec2 centre;
  double width = 0.0;   // gripper opening, along (cos angle, sin angle)
  double height = 0.0;  // plate size, across the opening
  double angle = 0.0;   // radians in [-pi/2, pi/2), image axes (x right, y down)
  int object_id = 0;    // 1-based id of the object it grasps

  // Corners in the Cornell order: p0->p1 runs along the opening (length width), p1->p2 along a
  // plate (length height); the plates are the edges p1-p2 and p3-p0.
  std::array<Vec2, 4> corners() const { return rotated_rect(centre, width, height, angle); }
};

// Wraps an angle into [-pi/2, pi/2): a grasp and its 180-degree turn are the same grasp.
double wrap_half_turn(double angle);

}  // namespace edgegrasp::sim
