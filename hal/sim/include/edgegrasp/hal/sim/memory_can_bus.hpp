#pragma once
// An in-memory CAN network for unit tests: every port attached to a MemoryCanNetwork receives what
// the others send, in order, timestamped by the injected clock. Single-threaded by design (tests
// drive all nodes from one loop); the network records every frame for exact-sequence assertions.
#include <cstddef>
#include <deque>
#include <memory>
#include <vector>

#include "edgegrasp/hal/can_bus.hpp"
#include "edgegrasp/hal/clock.hpp"

namespace edgegrasp::hal::sim {

class MemoryCanPort;

class MemoryCanNetwork {
 public:
  explicit MemoryCanNetwork(const Clock& clock) : clock_(clock) {}
  MemoryCanNetwork(const MemoryCanNetwork&) = delete;
  MemoryCanNetwork& operator=(const MemoryCanNetwork&) = delete;
  ~MemoryCanNetwork();

  /// A new node on the bus; `rx_capacity` frames are queued before further ones count as dropped.
  std::unique_ptr<MemoryCanPort> attach(std::size_t rx_capacity = 256);

  /// Delivers a controller error frame to every port that enabled error frames.
  void inject_error(uint32_t error_class, std::initializer_list<uint8_t> bytes);

  /// Every data frame sent on the bus so far, in bus order.
  const std::vector<CanFrame>& log() const { return log_; }
  void clear_log() { log_.clear(); }

 private:
  friend class MemoryCanPort;
  void deliver(const MemoryCanPort* from, CanFrame frame);
  void detach(MemoryCanPort* port);

  const Clock& clock_;
  std::vector<MemoryCanPort*> ports_;
  std::vector<CanFrame> log_;
};

class MemoryCanPort final : public CanBus {
 public:
  ~MemoryCanPort() override;
  CanResult send(const CanFrame& frame) override;
  CanResult receive(CanFrame& out) override;
  bool wait_readable(std::chrono::milliseconds timeout) override;
  CanResult set_filters(std::span<const CanFilter> filters) override;
  CanResult set_error_frames(bool enabled) override;
  CanCounters counters() const override { return counters_; }

  /// When false, send() answers kWouldBlock (a full TX queue), to test retry paths.
  void set_tx_ready(bool ready) { tx_ready_ = ready; }
  /// When true, the port also receives its own frames (like CAN_RAW_RECV_OWN_MSGS).
  void set_receive_own(bool enabled) { receive_own_ = enabled; }
  std::size_t pending() const { return rx_.size(); }

 private:
  friend class MemoryCanNetwork;
  MemoryCanPort(MemoryCanNetwork& network, std::size_t rx_capacity)
      : network_(&network), capacity_(rx_capacity) {}
  void accept(const CanFrame& frame, bool own);
  bool passes_filters(const CanFrame& frame) const;

  MemoryCanNetwork* network_;
  std::size_t capacity_;
  std::deque<CanFrame> rx_;
  std::vector<CanFilter> filters_;
  CanCounters counters_;
  bool tx_ready_ = true;
  bool receive_own_ = false;
  bool error_frames_ = false;
};

}  // namespace edgegrasp::hal::sim
