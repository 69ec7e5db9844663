#include "edgegrasp/hal/canopen/supervisor.hpp"

#include <chrono>
#include <cmath>

#include "edgegrasp/hal/canopen/emcy.hpp"

namespace edgegrasp::hal::canopen {

Supervisor::Supervisor(const GripperConfig& config)
    : node_(config.node_id),
      heartbeat_(config.node_id, config.heartbeat_consumer_time()),
      counts_per_s_(static_cast<double>(config.velocity_counts_per_s())),
      margin_(config.motion_margin) {}

Supervisor::Verdict Supervisor::on_frame(const CanFrame& frame, TimePoint now, const Watch& watch) {
  if (const auto state = heartbeat_.on_frame(frame, now)) {
    if (*state == NmtState::kBootUp && watch.configured) {
      return {true,
              {.error = Error::kNodeStateChanged,
               .kind = GripperFault::kCommunicationLost,
               .needs_bringup = true}};
    }
    if (watch.operational && *state != NmtState::kOperational) {
      return {true,
              {.error = Error::kNodeStateChanged,
               .kind = GripperFault::kCommunicationLost,
               .quick_stop = true,
               .needs_bringup = true}};
    }
    return {true, {}};
  }
  if (const auto emcy = parse_emcy(frame, node_)) {
    if (emcy->error_code != kEmcyNoError && watch.emergencies) {
      return {true,
              {.error = Error::kEmergency,
               .kind = GripperFault::kEmergency,
               .code = emcy->error_code,
               .quick_stop = true}};
    }
    return {true, {}};
  }
  return {};
}

Fault Supervisor::poll_heartbeat(TimePoint now) {
  if (!heartbeat_.poll_lost(now)) return {};
  heartbeat_.disarm();
  return {.error = Error::kHeartbeatLost,
          .kind = GripperFault::kCommunicationLost,
          .quick_stop = true,
          .needs_bringup = true};
}

void Supervisor::arm_watchdog(TimePoint now, int32_t from, int32_t to) {
  // 1.5 x the nominal travel time plus a fixed margin.
  const double distance = std::abs(static_cast<double>(to) - from);
  const double seconds = 1.5 * distance / counts_per_s_;
  watchdog_deadline_ =
      now + std::chrono::duration_cast<Duration>(std::chrono::duration<double>(seconds)) + margin_;
}

Fault Supervisor::check_watchdog(TimePoint now) const {
  if (now < watchdog_deadline_) return {};
  return {.error = Error::kMotionTimeout, .kind = GripperFault::kMotionTimeout, .quick_stop = true};
}

}  // namespace edgegrasp::hal::canopen
