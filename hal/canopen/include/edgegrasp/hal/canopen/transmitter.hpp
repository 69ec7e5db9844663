#pragma once
// Sends frames in order, keeping the ones the bus answered kWouldBlock (EAGAIN/ENOBUFS) and
// retrying them on flush(); a bounded backlog turns a dead bus into an error instead of memory.
#include <cstddef>
#include <deque>

#include "edgegrasp/hal/can_bus.hpp"

namespace edgegrasp::hal::canopen {

class Transmitter {
 public:
  explicit Transmitter(CanBus& bus, std::size_t max_backlog = 32) : bus_(bus), max_(max_backlog) {}
  /// Sends now, or queues behind earlier frames. False: backlog full or the bus is down.
  bool send(const CanFrame& frame);
  /// Retries queued frames; false if the bus is down.
  bool flush();
  std::size_t backlog() const { return backlog_.size(); }
  CanBus& bus() { return bus_; }

 private:
  CanBus& bus_;
  std::size_t max_;
  std::deque<CanFrame> backlog_;
};

}  // namespace edgegrasp::hal::canopen
