#include "edgegrasp/hal/linux/socketcan_bus.hpp"

#include <fcntl.h>
#include <linux/can.h>
#include <linux/can/error.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <poll.h>
#include <sys/socket.h>
#include <sys/time.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <ctime>

namespace edgegrasp::hal::linuxhal {
namespace {

constexpr std::size_t kMaxFilters = 64;

// The kernel stamps frames with CLOCK_REALTIME; move the stamp into the monotonic domain by the
// current offset between the two clocks (exact up to a clock step between the two reads).
TimePoint to_monotonic(const timeval& tv) {
  timespec real{};
  timespec mono{};
  clock_gettime(CLOCK_REALTIME, &real);
  clock_gettime(CLOCK_MONOTONIC, &mono);
  const int64_t real_ns = int64_t{real.tv_sec} * 1'000'000'000 + real.tv_nsec;
  const int64_t mono_ns = int64_t{mono.tv_sec} * 1'000'000'000 + mono.tv_nsec;
  const int64_t stamp_ns = int64_t{tv.tv_sec} * 1'000'000'000 + int64_t{tv.tv_usec} * 1000;
  return TimePoint{Duration{mono_ns - (real_ns - stamp_ns)}};
}

}  // namespace

std::unique_ptr<SocketCanBus> SocketCanBus::open(const std::string& interface, std::string& error) {
  if (interface.empty() || interface.size() >= IFNAMSIZ) {
    error = "invalid CAN interface name '" + interface + "'";
    return nullptr;
  }
  const int fd = ::socket(PF_CAN, SOCK_RAW | SOCK_NONBLOCK | SOCK_CLOEXEC, CAN_RAW);
  if (fd < 0) {
    error = errno == EAFNOSUPPORT || errno == EPROTONOSUPPORT
                ? "CAN sockets unsupported by this kernel (CONFIG_CAN / can-raw missing)"
                : std::string("socket(PF_CAN): ") + std::strerror(errno);
    return nullptr;
  }
  std::unique_ptr<SocketCanBus> bus(new SocketCanBus(fd));
  const unsigned index = if_nametoindex(interface.c_str());
  if (index == 0) {
    error = "no CAN interface '" + interface + "'";
    return nullptr;
  }
  const int on = 1;
  const can_err_mask_t no_errors = 0;
  if (setsockopt(fd, SOL_CAN_RAW, CAN_RAW_RECV_OWN_MSGS, &on, sizeof on) != 0 ||
      setsockopt(fd, SOL_SOCKET, SO_TIMESTAMP, &on, sizeof on) != 0 ||
      setsockopt(fd, SOL_SOCKET, SO_RXQ_OVFL, &on, sizeof on) != 0 ||
      setsockopt(fd, SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &no_errors, sizeof no_errors) != 0) {
    error = std::string("setsockopt: ") + std::strerror(errno);
    return nullptr;
  }
  sockaddr_can addr{};
  addr.can_family = AF_CAN;
  addr.can_ifindex = static_cast<int>(index);
  if (bind(fd, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) != 0) {
    error = "bind to '" + interface + "': " + std::strerror(errno);
    return nullptr;
  }
  return bus;
}

SocketCanBus::~SocketCanBus() {
  if (fd_ >= 0) ::close(fd_);
}

CanResult SocketCanBus::send(const CanFrame& frame) {
  const uint32_t mask = frame.extended() ? CanFrame::kExtIdMask : CanFrame::kStdIdMask;
  if (frame.len > CanFrame::kMaxLen || (frame.id & ~mask) != 0 || frame.error()) {
    ++counters_.errors;
    return CanResult::kInvalid;
  }
  can_frame raw{};
  raw.can_id = frame.id;
  if (frame.extended()) raw.can_id |= CAN_EFF_FLAG;
  if (frame.remote()) raw.can_id |= CAN_RTR_FLAG;
  raw.len = frame.len;
  std::memcpy(raw.data, frame.data.data(), frame.len);
  const ssize_t n = ::write(fd_, &raw, sizeof raw);
  if (n == static_cast<ssize_t>(sizeof raw)) {
    ++counters_.tx_frames;
    return CanResult::kOk;
  }
  if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK || errno == ENOBUFS || errno == EINTR)) {
    ++counters_.tx_retry;  // the qdisc/driver queue is full: the caller keeps the frame
    return CanResult::kWouldBlock;
  }
  ++counters_.errors;
  return CanResult::kDown;
}

CanResult SocketCanBus::receive(CanFrame& out) {
  for (;;) {
    can_frame raw{};
    iovec iov{&raw, sizeof raw};
    alignas(cmsghdr) char control[CMSG_SPACE(sizeof(timeval)) + CMSG_SPACE(sizeof(uint32_t))];
    msghdr msg{};
    msg.msg_iov = &iov;
    msg.msg_iovlen = 1;
    msg.msg_control = control;
    msg.msg_controllen = sizeof control;
    const ssize_t n = ::recvmsg(fd_, &msg, MSG_DONTWAIT);
    if (n < 0) {
      if (errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR) return CanResult::kWouldBlock;
      ++counters_.errors;
      return CanResult::kDown;
    }
    if (n != static_cast<ssize_t>(sizeof raw)) {
      ++counters_.errors;  // a CAN FD frame on an FD-capable interface: not ours to handle
      continue;
    }
    timeval stamp{};
    bool have_stamp = false;
    for (cmsghdr* c = CMSG_FIRSTHDR(&msg); c != nullptr; c = CMSG_NXTHDR(&msg, c)) {
      if (c->cmsg_level != SOL_SOCKET) continue;
      if (c->cmsg_type == SO_TIMESTAMP) {
        std::memcpy(&stamp, CMSG_DATA(c), sizeof stamp);
        have_stamp = true;
      } else if (c->cmsg_type == SO_RXQ_OVFL) {
        uint32_t drops = 0;
        std::memcpy(&drops, CMSG_DATA(c), sizeof drops);
        counters_.rx_dropped += static_cast<uint32_t>(drops - kernel_drops_);  // modulo 2^32
        kernel_drops_ = drops;
      }
    }
    if ((msg.msg_flags & MSG_CONFIRM) != 0) {
      ++counters_.tx_confirmed;  // our own frame, back from the driver: it was transmitted
      continue;
    }
    CanFrame frame;
    if ((raw.can_id & CAN_ERR_FLAG) != 0) {
      frame.flags = CanFrame::kError;
      frame.id = raw.can_id & CAN_ERR_MASK;
    } else {
      if ((raw.can_id & CAN_EFF_FLAG) != 0) {
        frame.flags |= CanFrame::kExtended;
        frame.id = raw.can_id & CAN_EFF_MASK;
      } else {
        frame.id = raw.can_id & CAN_SFF_MASK;
      }
      if ((raw.can_id & CAN_RTR_FLAG) != 0) frame.flags |= CanFrame::kRemote;
    }
    frame.len = std::min<uint8_t>(raw.len, CanFrame::kMaxLen);
    std::memcpy(frame.data.data(), raw.data, frame.len);
    if (have_stamp) {
      frame.timestamp = to_monotonic(stamp);
    } else {
      frame.timestamp = SteadyClock{}.now();
    }
    if (frame.error()) {
      ++counters_.error_frames;
    } else if (!passes_filters(frame)) {
      ++counters_.rx_filtered;
      continue;
    }
    ++counters_.rx_frames;
    out = frame;
    return CanResult::kOk;
  }
}

bool SocketCanBus::wait_readable(std::chrono::milliseconds timeout) {
  pollfd p{fd_, POLLIN, 0};
  return ::poll(&p, 1, static_cast<int>(timeout.count())) > 0 && (p.revents & POLLIN) != 0;
}

CanResult SocketCanBus::set_filters(std::span<const CanFilter> filters) {
  if (filters.size() > kMaxFilters) return CanResult::kInvalid;
  filters_.assign(filters.begin(), filters.end());
  return CanResult::kOk;
}

CanResult SocketCanBus::set_error_frames(bool enabled) {
  const can_err_mask_t mask = enabled ? CAN_ERR_MASK : 0;
  if (setsockopt(fd_, SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &mask, sizeof mask) != 0) {
    return CanResult::kDown;
  }
  return CanResult::kOk;
}

bool SocketCanBus::passes_filters(const CanFrame& frame) const {
  if (filters_.empty()) return true;
  return std::any_of(filters_.begin(), filters_.end(), [&](const CanFilter& f) {
    return f.extended == frame.extended() && (frame.id & f.mask) == (f.id & f.mask);
  });
}

}  // namespace edgegrasp::hal::linuxhal
