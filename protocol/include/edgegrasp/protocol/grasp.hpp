// The grasp as it travels on the wire (GRASPS) and as the edge hands it to the gripper logic.
#pragma once

#include <cstdint>

namespace edgegrasp::protocol {

// Axis-aligned box of the object a grasp belongs to, in input-image pixels.
struct ObjectBox {
  float x0 = 0, y0 = 0, x1 = 0, y1 = 0;
  friend bool operator==(const ObjectBox&, const ObjectBox&) = default;
};

// A grasp rectangle in input-image pixels (SPEC.md §5.4).
// width: the gripper opening (along the angle); height: the plate size (across it);
// angle: radians in [-pi/2, pi/2) from the image x axis towards +y, the direction (cos a, sin a)
// in image coordinates: with y pointing down that is clockwise on screen; score in [0, 1].
struct Grasp {
  float cx = 0, cy = 0, width = 0, height = 0, angle = 0, score = 0;
  ObjectBox object;
  std::uint16_t object_id = 0;  // index of the object within this frame's detections
  friend bool operator==(const Grasp&, const Grasp&) = default;
};

}  // namespace edgegrasp::protocol
