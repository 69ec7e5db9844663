#include "edgegrasp/link/tcp_info.hpp"

// <linux/tcp.h> (not <netinet/tcp.h>): glibc's struct tcp_info stops before tcpi_delivery_rate.
#include <linux/sockios.h>
#include <linux/tcp.h>
#include <netinet/in.h>
#include <sys/ioctl.h>
#include <sys/socket.h>

#include <cstddef>
#include <cstring>

namespace edgegrasp::link {

std::optional<TcpInfo> read_tcp_info(int fd) {
  struct tcp_info raw;
  std::memset(&raw, 0, sizeof raw);
  socklen_t len = sizeof raw;
  if (::getsockopt(fd, IPPROTO_TCP, TCP_INFO, &raw, &len) != 0) return std::nullopt;
  TcpInfo info;
  info.rtt_us = raw.tcpi_rtt;
  info.rtt_var_us = raw.tcpi_rttvar;
  info.unacked = raw.tcpi_unacked;
  // Older kernels return a shorter struct: only trust fields that were filled in.
  constexpr auto kRateEnd =
      offsetof(struct tcp_info, tcpi_delivery_rate) + sizeof raw.tcpi_delivery_rate;
  if (len >= kRateEnd) info.delivery_rate_bps = raw.tcpi_delivery_rate * 8U;
  constexpr auto kAckedEnd =
      offsetof(struct tcp_info, tcpi_bytes_acked) + sizeof raw.tcpi_bytes_acked;
  if (len >= kAckedEnd) info.bytes_acked = raw.tcpi_bytes_acked;
  info.app_limited = (raw.tcpi_delivery_rate_app_limited != 0U);
  int queued = 0;
  if (::ioctl(fd, SIOCOUTQ, &queued) == 0 && queued > 0) {
    info.send_queue_bytes = static_cast<std::uint32_t>(queued);
  }
  return info;
}

}  // namespace edgegrasp::link
