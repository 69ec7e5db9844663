#include "edgegrasp/hal/canopen/nmt.hpp"

namespace edgegrasp::hal::canopen {

CanFrame nmt_frame(NmtCommand command, uint8_t node) {
  return CanFrame::make(kCobNmt, {static_cast<uint8_t>(command), node});
}

CanFrame heartbeat_frame(uint8_t node, NmtState state) {
  return CanFrame::make(kCobHeartbeat + node, {static_cast<uint8_t>(state)});
}

std::optional<NmtState> parse_heartbeat(const CanFrame& frame, uint8_t node) {
  if (frame.error() || frame.remote() || frame.extended() || frame.id != kCobHeartbeat + node ||
      frame.len != 1) {
    return std::nullopt;
  }
  // Bit 7 is the toggle bit of node guarding, not part of the state.
  switch (frame.data[0] & 0x7F) {
    case 0x00:
      return NmtState::kBootUp;
    case 0x04:
      return NmtState::kStopped;
    case 0x05:
      return NmtState::kOperational;
    case 0x7F:
      return NmtState::kPreOperational;
    default:
      return std::nullopt;
  }
}

}  // namespace edgegrasp::hal::canopen
