#pragma once
// One connection: TLS handshake (when TLS), HELLO, then FRAME/PING until BYE, an error, a
// timeout or a drain. Everything below runs on the session's strand (the socket's executor),
// so no member needs a lock; the processor's completions are posted back onto it.
#include <array>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/ssl/stream.hpp>
#include <boost/asio/steady_timer.hpp>
#include <cstdint>
#include <deque>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "edgegrasp/protocol/parser.hpp"
#include "session_context.hpp"

namespace edgegrasp::server::net {

using TlsStream = boost::asio::ssl::stream<boost::asio::ip::tcp::socket>;
using PlainStream = boost::asio::ip::tcp::socket;

template <class Stream>
class Session : public SessionHandle, public std::enable_shared_from_this<Session<Stream>> {
 public:
  Session(Stream stream, std::shared_ptr<SessionContext> ctx, std::uint64_t id);
  ~Session() override;
  Session(const Session&) = delete;
  Session& operator=(const Session&) = delete;

  void start();
  void drain() override;
  void displace(std::string reason) override;

 private:
  enum class Phase { kHandshake, kAwaitHello, kActive, kDraining, kClosing, kClosed };
  enum class Deadline { kHandshake, kIdle, kDrain };

  void on_handshake(const boost::system::error_code& ec);
  void do_read();
  void on_read(const boost::system::error_code& ec, std::size_t n);
  void handle(const protocol::EnvelopeView& envelope);
  void on_hello(const protocol::HelloView& hello);
  void on_frame(std::uint32_t seq, const protocol::FrameView& frame);
  void on_outcome(std::uint32_t seq, Clock::time_point received, FrameOutcome&& outcome);
  void refuse(protocol::ErrorCode code, std::string reason);
  void protocol_error(protocol::ErrorCode code, std::string text);
  void begin_drain(protocol::ErrorCode reason);
  void maybe_finish_drain();
  void send(protocol::Message message);
  void do_write();
  void on_write(const boost::system::error_code& ec);
  void arm(Deadline which, std::chrono::milliseconds after);
  void on_deadline(Deadline which);
  void fail(const boost::system::error_code& ec, const char* what);
  template <class... Args>
  void warn_unauthenticated(fmt::format_string<Args...> format, Args&&... args);
  void close_now();
  [[nodiscard]] std::string who() const;
  boost::asio::ip::tcp::socket& socket();

  Stream stream_;
  boost::asio::steady_timer timer_;
  std::shared_ptr<SessionContext> ctx_;
  const std::uint64_t id_;
  std::string remote_;

  Phase phase_ = Phase::kHandshake;
  protocol::Parser parser_;
  std::array<std::uint8_t, 16 * 1024> read_buffer_{};
  bool reading_ = false;
  bool writing_ = false;
  bool close_after_write_ = false;
  std::deque<std::vector<std::uint8_t>> outgoing_;
  std::uint64_t timer_generation_ = 0;

  std::optional<std::string> certificate_id_;
  protocol::Hello hello_;
  std::uint32_t last_in_seq_ = 0;
  std::uint32_t out_seq_ = 0;
  std::size_t in_flight_ = 0;
  protocol::ErrorCode drain_reason_ = protocol::ErrorCode::kOk;
};

extern template class Session<TlsStream>;
extern template class Session<PlainStream>;

}  // namespace edgegrasp::server::net
