#pragma once
// The kernel's own view of a TCP connection (getsockopt TCP_INFO): smoothed RTT and the delivery
// rate of the last ACKed flight, the uplink estimator's second source beside write completions.
#include <cstdint>
#include <optional>

namespace edgegrasp::link {

struct TcpInfo {
  std::uint32_t rtt_us = 0;             // tcpi_rtt: smoothed RTT
  std::uint32_t rtt_var_us = 0;         // tcpi_rttvar
  std::uint64_t delivery_rate_bps = 0;  // tcpi_delivery_rate (bytes/s) * 8; 0 when unknown
  std::uint32_t unacked = 0;            // tcpi_unacked: segments in flight
  std::uint64_t bytes_acked = 0;        // tcpi_bytes_acked
  bool app_limited = false;             // the rate sample was limited by the sender, not the path
  std::uint32_t send_queue_bytes = 0;   // SIOCOUTQ: written by us, not yet ACKed by the peer
};

// nullopt when the descriptor is not a TCP socket or the kernel refuses.
std::optional<TcpInfo> read_tcp_info(int fd);

}  // namespace edgegrasp::link
