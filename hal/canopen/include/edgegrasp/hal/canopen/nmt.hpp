#pragma once
// NMT master commands and the heartbeat message (CiA 301 §7.2.8).
#include <cstdint>
#include <optional>

#include "edgegrasp/hal/can_frame.hpp"
#include "edgegrasp/hal/canopen/protocol.hpp"

namespace edgegrasp::hal::canopen {

/// The NMT command frame 000#<cmd><node>; node 0 addresses every node.
CanFrame nmt_frame(NmtCommand command, uint8_t node);

/// The heartbeat a node sends: 7<node>#<state>.
CanFrame heartbeat_frame(uint8_t node, NmtState state);

/// The state in a heartbeat from `node`, or nullopt when `frame` is not one (or is malformed).
std::optional<NmtState> parse_heartbeat(const CanFrame& frame, uint8_t node);

}  // namespace edgegrasp::hal::canopen
