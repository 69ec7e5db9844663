#pragma once
// The robot's connection to the server, kept up for the life of the process: TCP (TLS 1.3 with
// mutual authentication, or plaintext against a server started --insecure), HELLO/HELLO_ACK,
// FRAME/GRASPS matched by sequence number, PING/PONG for RTT, BYE on close, and reconnection with
// exponential backoff and jitter whenever the connection fails.
//
// Threading: the link owns one I/O thread. send(), next_event() and close() may be called from
// any one other thread (the robot's frame loop).
//
// Freshness: every connection has an epoch (1, 2, ...). A frame belongs to the epoch it was
// written on, wire sequence numbers are assigned when the frame is written, and the map from
// sequence numbers back to frames lives with that connection only, so an answer can only ever be
// matched to a frame of the same connection. next_event() additionally drops any answer whose
// epoch is no longer the current one: no answer to a frame sent before a reconnect is delivered.
//
// Memory: send() allocates nothing once the link runs. The frame's bytes are copied into one of
// 2 x max_queued_frames + 1 send slots made at construction, whose buffers keep their capacity
// (frame_slot_bytes each; a bigger frame grows its slot once), and the I/O thread is woken by at
// most one posted handler at a time, whose memory is a block the link owns. The I/O thread keeps
// its queue, its frames in flight and the events in storage reserved per connection or at
// construction; only answers (their grasps), drops and disconnects allocate there.
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>

#include "edgegrasp/link/backoff.hpp"
#include "edgegrasp/link/tcp_info.hpp"
#include "edgegrasp/link/tls.hpp"
#include "edgegrasp/protocol/message_view.hpp"
#include "edgegrasp/protocol/messages.hpp"

namespace edgegrasp::link {

using Clock = std::chrono::steady_clock;

struct LinkOptions {
  std::string host = "127.0.0.1";
  std::uint16_t port = 0;
  std::optional<TlsFiles> tls;            // nullopt: plaintext (a server started --insecure)
  std::string server_name = "localhost";  // checked against the server certificate's SAN
  protocol::Hello hello;                  // sent on every (re)connection
  std::chrono::milliseconds connect_timeout{3000};  // TCP connect + TLS handshake + HELLO_ACK
  std::chrono::milliseconds ping_period{500};
  // No byte from the server for this long (PONGs included), and no new data of ours ACKed by its
  // kernel (TCP_INFO), ends the connection: a server that vanished without a FIN (power loss,
  // cable) is noticed within this time, while a slow uplink that still delivers is not dropped.
  std::chrono::milliseconds silence_timeout{3000};
  BackoffPolicy backoff;
  std::uint64_t jitter_seed = 0;  // 0: from std::random_device
  // Frames waiting for the socket. When full the oldest waiting frame is dropped (latest frame
  // wins, as on the server): the robot never acts on a stale picture because the uplink is slow.
  std::size_t max_queued_frames = 2;
  // Bytes reserved in each send slot at construction (a bigger frame grows its slot once).
  std::size_t frame_slot_bytes = 64 * 1024;
};

using FrameId = std::uint64_t;  // assigned by send(), increasing over the link's lifetime

struct LinkEvent {
  enum class Kind : std::uint8_t {
    kConnected,      // HELLO_ACK accepted; `ack`, new `epoch`
    kDisconnected,   // the connection ended; `detail` says why; a reconnect is scheduled
    kWritten,        // a frame left for the socket: `bytes`, `write_time`, `tcp`
    kDropped,        // a frame was never written (superseded, or its connection ended)
    kGrasps,         // the server answered a frame: `grasps`
    kRtt,            // a PONG came back: `rtt`, `tcp`
    kServerError,    // the server sent ERROR (then it closes): `detail`
    kConnectFailed,  // an attempt ended before HELLO_ACK: `detail` says why, `retry_in` when next
  };
  Kind kind = Kind::kConnected;
  std::uint64_t epoch = 0;
  Clock::time_point at{};        // when the I/O thread saw it
  FrameId frame = 0;             // kWritten, kDropped, kGrasps
  std::uint32_t seq = 0;         // kWritten, kGrasps: the wire sequence number
  protocol::HelloAck ack;        // kConnected
  protocol::Grasps grasps;       // kGrasps
  std::size_t bytes = 0;         // kWritten: the frame's bytes on the wire (+ header)
  Clock::duration write_time{};  // kWritten: handed to the stream -> write completed
  Clock::duration rtt{};         // kRtt
  std::optional<TcpInfo> tcp;    // kWritten, kRtt
  std::string detail;            // kDisconnected, kDropped, kServerError, kConnectFailed
  std::uint32_t attempt = 0;     // kConnectFailed: failed attempts in a row (1, 2, ...)
  Clock::duration retry_in{};    // kConnectFailed: the back-off before the next attempt
};

struct LinkStats {
  std::uint64_t connects = 0;  // accepted HELLOs
  std::uint64_t failures = 0;  // connection attempts or connections that failed
  std::uint64_t frames_written = 0;
  std::uint64_t frames_dropped = 0;  // superseded in the queue or lost with a connection
  std::uint64_t stale_answers = 0;   // answers dropped because a reconnect happened since
};

class RobotLink {
 public:
  // Starts the I/O thread, which connects in the background. Throws std::runtime_error when the
  // TLS files cannot be loaded (a configuration error, not a network one).
  explicit RobotLink(LinkOptions options);
  ~RobotLink();  // close(0 ms)
  RobotLink(const RobotLink&) = delete;
  RobotLink& operator=(const RobotLink&) = delete;

  // Queues a FRAME on the current connection. nullopt when there is none (connecting, backing
  // off, closed): the caller keeps its frame and tries the next one later.
  // The frame's bytes are copied: the caller's buffer may be reused as soon as send() returns.
  std::optional<FrameId> send(const protocol::FrameView& frame);
  std::optional<FrameId> send(const protocol::Frame& frame);

  // The next event, waiting up to `timeout`; nullopt on timeout. Answers of an earlier epoch are
  // dropped here (counted in stats().stale_answers), never returned.
  std::optional<LinkEvent> next_event(std::chrono::milliseconds timeout);

  bool connected() const;
  std::uint64_t epoch() const;
  std::uint32_t max_payload() const;  // the server's limit from HELLO_ACK (0 before the first)
  LinkStats stats() const;

  // Orderly shutdown: BYE, then wait up to `drain` for the server's BYE (it answers every frame
  // it accepted first; those answers are still delivered by next_event until then), then stop.
  void close(std::chrono::milliseconds drain);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace edgegrasp::link
