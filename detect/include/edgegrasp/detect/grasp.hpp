#pragma once
// A detected grasp (ARCHITECTURE.md's contract): centre in input pixels, width = gripper opening,
// height = plate size, angle in radians in [-pi/2, pi/2) (the opening's direction, image axes),
// score, and the class (1..num_angle_bins) it came from.
namespace edgegrasp::detect {

struct Grasp {
  float cx = 0.0F, cy = 0.0F, width = 0.0F, height = 0.0F, angle = 0.0F;
  float score = 0.0F;
  int angle_class = 0;
};

}  // namespace edgegrasp::detect
