#include "edgegrasp/hal/canopen/gripper_config.hpp"

#include <algorithm>
#include <cmath>

#include "edgegrasp/hal/canopen/protocol.hpp"

namespace edgegrasp::hal::canopen {

std::string GripperConfig::validate() const {
  if (node_id < 1 || node_id > kMaxNodeId) return "node_id must be 1..127";
  if (!(counts_per_m > 0.0) || !std::isfinite(counts_per_m)) return "counts_per_m must be positive";
  if (!std::isfinite(min_width_m) || !std::isfinite(max_width_m) || !(max_width_m > min_width_m)) {
    return "max_width_m must exceed min_width_m";
  }
  if (std::abs((max_width_m - width_at_zero_m) * counts_per_m) > 2.0e9 ||
      std::abs((min_width_m - width_at_zero_m) * counts_per_m) > 2.0e9) {
    return "width range does not fit 32-bit position counts";
  }
  if (!(rated_force_n > 0.0) || !(max_force_n > 0.0) || max_force_n > rated_force_n * 1.0) {
    return "max_force_n must be in (0, rated_force_n]";
  }
  if (!(speed_m_s > 0.0) || speed_m_s * counts_per_m > 4.0e9) return "speed_m_s out of range";
  const auto ms = [](Duration d) {
    return std::chrono::duration_cast<std::chrono::milliseconds>(d).count();
  };
  if (ms(heartbeat_period) < 1 || ms(heartbeat_period) > 65535)
    return "heartbeat_period must be 1..65535 ms";
  if (ms(tpdo_event_timer) > 65535) return "tpdo_event_timer must be <= 65535 ms";
  if (sdo_timeout <= Duration::zero() || state_timeout <= Duration::zero() ||
      max_command_age <= Duration::zero()) {
    return "timeouts must be positive";
  }
  return {};
}

int32_t GripperConfig::width_to_counts(double width_m) const {
  return static_cast<int32_t>(std::lround((width_m - width_at_zero_m) * counts_per_m));
}

double GripperConfig::counts_to_width(int32_t counts) const {
  return width_at_zero_m + static_cast<double>(counts) / counts_per_m;
}

uint32_t GripperConfig::velocity_counts_per_s() const {
  return static_cast<uint32_t>(std::lround(speed_m_s * counts_per_m));
}

uint16_t GripperConfig::force_to_permille(double force_n) const {
  const double f = std::clamp(force_n, 0.0, max_force_n);
  return static_cast<uint16_t>(std::lround(f / rated_force_n * 1000.0));
}

}  // namespace edgegrasp::hal::canopen
