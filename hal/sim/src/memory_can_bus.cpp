#include "edgegrasp/hal/sim/memory_can_bus.hpp"

#include <algorithm>

namespace edgegrasp::hal::sim {

namespace {
constexpr std::size_t kMaxFilters = 64;  // same order as the kernel's per-socket practice

bool valid(const CanFrame& frame) {
  if (frame.len > CanFrame::kMaxLen) return false;
  const uint32_t mask = frame.extended() ? CanFrame::kExtIdMask : CanFrame::kStdIdMask;
  return (frame.id & ~mask) == 0 && !frame.error();
}
}  // namespace

MemoryCanNetwork::~MemoryCanNetwork() {
  for (MemoryCanPort* port : ports_) port->network_ = nullptr;
}

std::unique_ptr<MemoryCanPort> MemoryCanNetwork::attach(std::size_t rx_capacity) {
  std::unique_ptr<MemoryCanPort> port(new MemoryCanPort(*this, rx_capacity));
  ports_.push_back(port.get());
  return port;
}

void MemoryCanNetwork::inject_error(uint32_t error_class, std::initializer_list<uint8_t> bytes) {
  CanFrame frame = CanFrame::make(0, bytes);
  frame.id = error_class & CanFrame::kExtIdMask;
  frame.flags = CanFrame::kError;
  frame.timestamp = clock_.now();
  for (MemoryCanPort* port : ports_) {
    if (port->error_frames_) port->accept(frame, false);
  }
}

void MemoryCanNetwork::deliver(const MemoryCanPort* from, CanFrame frame) {
  frame.timestamp = clock_.now();
  log_.push_back(frame);
  for (MemoryCanPort* port : ports_) {
    if (port == from) {
      if (port->receive_own_) port->accept(frame, true);
      ++port->counters_.tx_confirmed;  // an in-memory bus never loses a transmitted frame
    } else {
      port->accept(frame, false);
    }
  }
}

void MemoryCanNetwork::detach(MemoryCanPort* port) {
  std::erase(ports_, port);
}

MemoryCanPort::~MemoryCanPort() {
  if (network_ != nullptr) network_->detach(this);
}

CanResult MemoryCanPort::send(const CanFrame& frame) {
  if (network_ == nullptr) return CanResult::kDown;
  if (!valid(frame)) {
    ++counters_.errors;
    return CanResult::kInvalid;
  }
  if (!tx_ready_) {
    ++counters_.tx_retry;
    return CanResult::kWouldBlock;
  }
  ++counters_.tx_frames;
  network_->deliver(this, frame);
  return CanResult::kOk;
}

CanResult MemoryCanPort::receive(CanFrame& out) {
  if (rx_.empty()) return network_ == nullptr ? CanResult::kDown : CanResult::kWouldBlock;
  out = rx_.front();
  rx_.pop_front();
  ++counters_.rx_frames;
  if (out.error()) ++counters_.error_frames;
  return CanResult::kOk;
}

bool MemoryCanPort::wait_readable(std::chrono::milliseconds /*timeout*/) {
  return !rx_.empty();
}

CanResult MemoryCanPort::set_filters(std::span<const CanFilter> filters) {
  if (filters.size() > kMaxFilters) return CanResult::kInvalid;
  filters_.assign(filters.begin(), filters.end());
  return CanResult::kOk;
}

CanResult MemoryCanPort::set_error_frames(bool enabled) {
  error_frames_ = enabled;
  return CanResult::kOk;
}

bool MemoryCanPort::passes_filters(const CanFrame& frame) const {
  if (filters_.empty() || frame.error()) return true;
  return std::any_of(filters_.begin(), filters_.end(), [&](const CanFilter& f) {
    return f.extended == frame.extended() && (frame.id & f.mask) == (f.id & f.mask);
  });
}

void MemoryCanPort::accept(const CanFrame& frame, bool /*own*/) {
  if (!passes_filters(frame)) {
    ++counters_.rx_filtered;
    return;
  }
  if (rx_.size() >= capacity_) {
    ++counters_.rx_dropped;
    return;
  }
  rx_.push_back(frame);
}

}  // namespace edgegrasp::hal::sim
