#pragma once
// The interface to the arm controller (outside this system): one JSON object per grasp, on one
// line, "edgegrasp.grasp_pose" version 1; edge_fw/calib/README.md documents every field. The
// transport (serial line, UDP, a ROS bridge) is the integrator's; the gripper itself is driven
// through hal::Gripper with gripper_open_width_m.
#include <cstdint>
#include <string>
#include <string_view>

#include "edgegrasp/edge_fw/calib/grasp_pose.hpp"
#include "edgegrasp/edge_fw/result.hpp"

namespace edgegrasp::edge_fw::calib {

inline constexpr int kArmMessageVersion = 1;

/// What the arm controller receives: the pose plus the frame it was computed from.
struct ArmGraspMessage {
  std::uint64_t frame_seq = 0;        ///< the FRAME's seq (protocol SPEC.md) the grasp answers
  std::uint64_t capture_time_us = 0;  ///< the frame's capture time, edge monotonic clock
  GraspPose pose;
};

/// One line of JSON (no newline inside; the caller adds the '\n' that frames it).
std::string to_json_line(const ArmGraspMessage& message);
/// The inverse, for controllers written against this library and for tests; fields checked.
Result<ArmGraspMessage> parse_arm_message(std::string_view json_line);

/// The width to pass to hal::Gripper::open before the approach: the opening plus clearance_mm
/// on each jaw, in metres (the HAL's unit); the driver clamps it to the gripper's range.
double gripper_open_width_m(const GraspPose& pose, double clearance_mm);

}  // namespace edgegrasp::edge_fw::calib
