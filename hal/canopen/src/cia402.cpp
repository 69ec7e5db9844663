#include "edgegrasp/hal/canopen/cia402.hpp"

namespace edgegrasp::hal::canopen::cia402 {

std::string_view to_string(State state) {
  switch (state) {
    case State::kNotReadyToSwitchOn:
      return "not-ready-to-switch-on";
    case State::kSwitchOnDisabled:
      return "switch-on-disabled";
    case State::kReadyToSwitchOn:
      return "ready-to-switch-on";
    case State::kSwitchedOn:
      return "switched-on";
    case State::kOperationEnabled:
      return "operation-enabled";
    case State::kQuickStopActive:
      return "quick-stop-active";
    case State::kFaultReactionActive:
      return "fault-reaction-active";
    case State::kFault:
      return "fault";
  }
  return "unknown";
}

}  // namespace edgegrasp::hal::canopen::cia402
