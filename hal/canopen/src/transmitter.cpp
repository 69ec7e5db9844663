#include "edgegrasp/hal/canopen/transmitter.hpp"

namespace edgegrasp::hal::canopen {

bool Transmitter::send(const CanFrame& frame) {
  if (!flush()) return false;
  if (backlog_.empty()) {
    const CanResult r = bus_.send(frame);
    if (r == CanResult::kOk) return true;
    if (r != CanResult::kWouldBlock) return false;
  }
  if (backlog_.size() >= max_) return false;
  backlog_.push_back(frame);
  return true;
}

bool Transmitter::flush() {
  while (!backlog_.empty()) {
    const CanResult r = bus_.send(backlog_.front());
    if (r == CanResult::kWouldBlock) return true;  // still busy; keep order, retry next poll
    if (r != CanResult::kOk) {
      if (r == CanResult::kDown) return false;
      // kInvalid cannot come from frames we built; drop it rather than block the queue forever.
    }
    backlog_.pop_front();
  }
  return true;
}

}  // namespace edgegrasp::hal::canopen
