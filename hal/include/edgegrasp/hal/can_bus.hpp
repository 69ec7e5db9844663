#pragma once
// A CAN controller as the application sees it: non-blocking send and receive of classic frames,
// acceptance filters, error frames and counters for everything that gets lost.
#include <chrono>
#include <cstdint>
#include <span>

#include "edgegrasp/hal/can_frame.hpp"

namespace edgegrasp::hal {

/// Return convention of every CanBus call.
enum class CanResult : uint8_t {
  kOk,          ///< done: the frame was queued for transmission / one frame was received
  kWouldBlock,  ///< try again later: TX queue full (EAGAIN/ENOBUFS) or no frame waiting
  kInvalid,     ///< the frame itself is malformed (len > 8, id out of range); never retry
  kDown,        ///< the interface is down or the socket failed; the bus must be reopened
};

/// Accept a frame when (frame.id & mask) == (id & mask); `extended` selects the identifier type.
struct CanFilter {
  uint32_t id = 0;
  uint32_t mask = 0;
  bool extended = false;
};

/// Everything a bus loses or reports is counted, never silently dropped.
struct CanCounters {
  uint64_t tx_frames = 0;     ///< frames accepted by send()
  uint64_t tx_confirmed = 0;  ///< own frames seen back from the bus (transmission confirmed)
  uint64_t tx_retry = 0;      ///< send() calls answered kWouldBlock
  uint64_t rx_frames = 0;     ///< frames handed to receive()
  uint64_t rx_dropped = 0;    ///< frames lost before receive() (queue overflow, kernel drops)
  uint64_t rx_filtered = 0;   ///< frames rejected by the acceptance filters (software filters)
  uint64_t error_frames = 0;  ///< controller error frames received
  uint64_t errors = 0;        ///< send/receive failures other than kWouldBlock
};

class CanBus {
 public:
  virtual ~CanBus() = default;

  /// Queues one frame for transmission. Never blocks. kWouldBlock: the queue is full, retry.
  virtual CanResult send(const CanFrame& frame) = 0;

  /// Takes the oldest received frame. Never blocks. kWouldBlock: nothing is waiting. Error frames
  /// come through here too, with CanFrame::kError set, when error reporting is enabled.
  virtual CanResult receive(CanFrame& out) = 0;

  /// Waits until a frame can be received or `timeout` passes; returns true if one is waiting.
  /// Backends without a blocking primitive return immediately (default).
  virtual bool wait_readable(std::chrono::milliseconds timeout) {
    (void)timeout;
    return false;
  }

  /// Replaces the acceptance filters; an empty list accepts every frame. kInvalid: too many.
  virtual CanResult set_filters(std::span<const CanFilter> filters) = 0;

  /// Enables delivery of controller error frames through receive() (off by default).
  virtual CanResult set_error_frames(bool enabled) = 0;

  virtual CanCounters counters() const = 0;
};

}  // namespace edgegrasp::hal
