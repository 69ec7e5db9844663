#pragma once
// CanBus on a Linux SocketCAN raw socket (ArduPilot's way): non-blocking, kernel receive
// timestamps (SO_TIMESTAMP), own-message loopback (CAN_RAW_RECV_OWN_MSGS) to confirm that a frame
// really went out, EAGAIN/ENOBUFS as "try again", SO_RXQ_OVFL for kernel drops, error frames.
// The kernel attaches its drop count to the next frame it queues, so rx_dropped catches up with a
// burst of drops when the following frame is received.
//
// Filters run in software on purpose: the kernel's CAN_RAW_FILTER would also hide our own
// looped-back frames, and transmission could no longer be confirmed. At 1 Mbit/s a bus carries at
// most ~8000 frames/s, which costs nothing to filter here.
#include <memory>
#include <string>
#include <vector>

#include "edgegrasp/hal/can_bus.hpp"
#include "edgegrasp/hal/clock.hpp"

namespace edgegrasp::hal::linuxhal {

class SocketCanBus final : public CanBus {
 public:
  /// Opens a raw CAN socket bound to `interface` (e.g. "vcan0", "can0"). nullptr with `error`
  /// set ("no CAN interface 'can7'", "CAN sockets unsupported by this kernel") on failure.
  static std::unique_ptr<SocketCanBus> open(const std::string& interface, std::string& error);
  ~SocketCanBus() override;
  SocketCanBus(const SocketCanBus&) = delete;
  SocketCanBus& operator=(const SocketCanBus&) = delete;

  CanResult send(const CanFrame& frame) override;
  CanResult receive(CanFrame& out) override;
  bool wait_readable(std::chrono::milliseconds timeout) override;
  CanResult set_filters(std::span<const CanFilter> filters) override;
  CanResult set_error_frames(bool enabled) override;
  CanCounters counters() const override { return counters_; }
  int fd() const { return fd_; }

 private:
  explicit SocketCanBus(int fd) : fd_(fd) {}
  bool passes_filters(const CanFrame& frame) const;

  int fd_;
  std::vector<CanFilter> filters_;
  CanCounters counters_;
  uint32_t kernel_drops_ = 0;  // last SO_RXQ_OVFL value (cumulative in the kernel, wraps at 2^32)
};

}  // namespace edgegrasp::hal::linuxhal
