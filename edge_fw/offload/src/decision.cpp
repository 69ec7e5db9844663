#include "edgegrasp/edge_fw/offload/decision.hpp"

namespace edgegrasp::edge_fw::offload {

std::string_view to_string(Reason reason) {
  switch (reason) {
    case Reason::kInitial:
      return "initial";
    case Reason::kHold:
      return "hold";
    case Reason::kSwitchBetter:
      return "switch_better";
    case Reason::kSwitchIneligible:
      return "switch_ineligible";
    case Reason::kSwitchExploded:
      return "switch_exploded";
    case Reason::kProbe:
      return "probe";
    case Reason::kFallback:
      return "fallback";
  }
  return "unknown";
}

}  // namespace edgegrasp::edge_fw::offload
