#pragma once
// Which grasp, if any, the gripper executes: the best one that is finite, scored above the
// threshold, fits the gripper's opening range once converted to millimetres, and comes from a
// frame young enough. Anything else is refused with the reason, so the log says why a frame's
// grasps were not acted on. This is the last gate before hal::Gripper.
#include <chrono>
#include <cstdint>
#include <functional>
#include <optional>
#include <span>
#include <string_view>

#include "edgegrasp/protocol/grasp.hpp"

namespace edgegrasp::edge_fw::app {

struct SelectorLimits {
  double min_score = 0.5;
  double min_opening_mm = 5.0;             // the gripper's closed width plus a margin
  double max_opening_mm = 85.0;            // its maximum stroke
  std::chrono::milliseconds max_age{500};  // capture -> decision
};

// The per-candidate reasons are declared in the order a candidate passes the checks (the
// selector reports the furthest one).
enum class Refusal : std::uint8_t {
  kNone,
  kNoGrasps,    // the server found none
  kStale,       // the frame is older than max_age (or from the future)
  kNotFinite,   // NaN/inf in a grasp, or in its converted opening
  kLowScore,    // every finite grasp scored below min_score
  kOutOfRange,  // every well-scored grasp's opening is outside [min, max] or not convertible
};
std::string_view to_string(Refusal r);

struct Selection {
  std::optional<std::size_t> index;  // into the grasps given; nullopt = refused
  double opening_mm = 0.0;           // of the chosen grasp
  Refusal refusal = Refusal::kNone;  // why nothing was chosen (the first reason that applied to
                                     // the best candidate that got furthest)
};

// Converts a grasp to its jaw opening in mm (the calibration); nullopt when it cannot (a ray
// that misses the table).
using OpeningMm = std::function<std::optional<double>(const protocol::Grasp&)>;

// `grasps` best first (as the server sends them); `age` = now - the frame's capture time.
Selection select_grasp(std::span<const protocol::Grasp> grasps, std::chrono::nanoseconds age,
                       const SelectorLimits& limits, const OpeningMm& opening_mm);

}  // namespace edgegrasp::edge_fw::app
