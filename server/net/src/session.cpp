#include "session.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>
#include <boost/asio/dispatch.hpp>
#include <boost/asio/post.hpp>
#include <boost/asio/write.hpp>

#include <type_traits>

#include "edgegrasp/protocol/encoder.hpp"
#include "edgegrasp/protocol/limits.hpp"
#include "edgegrasp/server/net/peer_identity.hpp"

namespace edgegrasp::server::net {

namespace asio = boost::asio;
using protocol::ErrorCode;
using tcp = asio::ip::tcp;

namespace {
constexpr bool is_aborted(const boost::system::error_code& ec) {
  return ec == asio::error::operation_aborted;
}
std::string truncate(std::string text, std::size_t max) {
  if (text.size() > max) text.resize(max);
  return text;
}
}  // namespace

template <class Stream>
Session<Stream>::Session(Stream stream, std::shared_ptr<SessionContext> ctx, std::uint64_t id)
    : stream_(std::move(stream)),
      timer_(stream_.get_executor()),
      ctx_(std::move(ctx)),
      id_(id),
      parser_(protocol::Limits{ctx_->config.limits.max_payload}) {
  boost::system::error_code ec;
  const auto ep = socket().remote_endpoint(ec);
  remote_ = ec ? std::string("?") : fmt::format("{}:{}", ep.address().to_string(), ep.port());
  ++ctx_->metrics->connections_open;
  ++ctx_->metrics->connections_total;
}

template <class Stream>
Session<Stream>::~Session() {
  --ctx_->metrics->connections_open;
  if (ctx_->on_closed) ctx_->on_closed(id_);
}

template <class Stream>
tcp::socket& Session<Stream>::socket() {
  if constexpr (std::is_same_v<Stream, TlsStream>) {
    return stream_.next_layer();
  } else {
    return stream_;
  }
}

template <class Stream>
std::string Session<Stream>::who() const {
  return hello_.device_id.empty()
             ? fmt::format("session {} ({})", id_, remote_)
             : fmt::format("device {} (session {}, {})", hello_.device_id, id_, remote_);
}

template <class Stream>
void Session<Stream>::start() {
  asio::dispatch(stream_.get_executor(), [self = this->shared_from_this()] {
    self->arm(Deadline::kHandshake, self->ctx_->config.limits.handshake_timeout);
    if constexpr (std::is_same_v<Stream, TlsStream>) {
      self->stream_.async_handshake(
          asio::ssl::stream_base::server,
          [self](const boost::system::error_code& ec) { self->on_handshake(ec); });
    } else {
      self->on_handshake({});
    }
  });
}

template <class Stream>
void Session<Stream>::on_handshake(const boost::system::error_code& ec) {
  if (phase_ != Phase::kHandshake) return;  // timed out or drained meanwhile
  if (ec) {
    // No client certificate, one from another CA, a TLS 1.2 or plaintext client: all end here.
    ++ctx_->metrics->connections_refused;
    warn_unauthenticated("{}: TLS handshake refused: {}", who(), ec.message());
    return close_now();
  }
  if (ctx_->on_tls_done) ctx_->on_tls_done(id_);
  if constexpr (std::is_same_v<Stream, TlsStream>) {
    certificate_id_ = peer_identity(stream_.native_handle());
    if (!certificate_id_) {
      ++ctx_->metrics->connections_refused;
      phase_ = Phase::kAwaitHello;
      return protocol_error(ErrorCode::kUnauthorized,
                            "client certificate has no usable identity (one CN of [A-Za-z0-9._-])");
    }
  }
  phase_ = Phase::kAwaitHello;
  do_read();
}

template <class Stream>
void Session<Stream>::do_read() {
  if (reading_ || phase_ == Phase::kDraining || phase_ >= Phase::kClosing) return;
  // Backpressure: a robot that does not read its answers stops being read.
  if (outgoing_.size() >= ctx_->config.limits.max_outgoing) return;
  reading_ = true;
  stream_.async_read_some(asio::buffer(read_buffer_), [self = this->shared_from_this()](
                                                          const boost::system::error_code& ec,
                                                          std::size_t n) { self->on_read(ec, n); });
}

template <class Stream>
void Session<Stream>::on_read(const boost::system::error_code& ec, std::size_t n) {
  reading_ = false;
  if (phase_ >= Phase::kClosing) return;
  if (ec) {
    if (phase_ == Phase::kDraining) return;  // the robot may close after its BYE; answers are lost
    return fail(ec, "read");
  }
  if (phase_ == Phase::kDraining) return;  // bytes after BYE / during shutdown are not processed
  if (phase_ == Phase::kActive) arm(Deadline::kIdle, ctx_->config.limits.idle_timeout);
  std::span<const std::uint8_t> in(read_buffer_.data(), n);
  while (!in.empty() && phase_ <= Phase::kActive) {
    auto event = parser_.next(in);
    if (event.kind == protocol::ParseEvent::Kind::kNeedMore) break;
    if (event.kind == protocol::ParseEvent::Kind::kError) {
      return protocol_error(event.error, event.detail);
    }
    handle(parser_.message());
  }
  do_read();
}

template <class Stream>
void Session<Stream>::handle(const protocol::EnvelopeView& envelope) {
  if (envelope.seq <= last_in_seq_) {
    return protocol_error(
        ErrorCode::kUnexpectedMessage,
        fmt::format("seq {} not above the previous {}", envelope.seq, last_in_seq_));
  }
  last_in_seq_ = envelope.seq;
  const auto& m = envelope.message;
  if (const auto* hello = std::get_if<protocol::HelloView>(&m)) return on_hello(*hello);
  if (phase_ != Phase::kActive) {
    if (std::holds_alternative<protocol::Bye>(m)) return close_now();
    return protocol_error(
        ErrorCode::kUnexpectedMessage,
        fmt::format("{} before HELLO", protocol::to_string(protocol::type_of(m))));
  }
  if (const auto* frame = std::get_if<protocol::FrameView>(&m))
    return on_frame(envelope.seq, *frame);
  if (const auto* ping = std::get_if<protocol::Ping>(&m)) {
    const auto now = std::chrono::duration_cast<std::chrono::microseconds>(
        std::chrono::system_clock::now().time_since_epoch());
    return send(protocol::Pong{ping->sent_us, static_cast<std::uint64_t>(now.count())});
  }
  if (std::holds_alternative<protocol::Bye>(m)) return begin_drain(ErrorCode::kOk);
  if (const auto* error = std::get_if<protocol::ErrorView>(&m)) {
    spdlog::warn("{}: peer sent ERROR {}: {}", who(), protocol::to_string(error->code),
                 error->text);
    return close_now();
  }
  protocol_error(
      ErrorCode::kUnexpectedMessage,
      fmt::format("{} is not sent by an edge", protocol::to_string(protocol::type_of(m))));
}

template <class Stream>
void Session<Stream>::on_hello(const protocol::HelloView& hello) {
  if (phase_ != Phase::kAwaitHello) {
    return protocol_error(ErrorCode::kUnexpectedMessage, "second HELLO");
  }
  hello_ = protocol::to_owned(hello);  // the id is shown in logs from here on, also when refused
  const auto& cfg = ctx_->config;
  const std::uint16_t version = std::min(hello.version_max, protocol::kProtocolVersion);
  if (version < hello.version_min || version < 1) {
    return refuse(ErrorCode::kUnsupportedVersion,
                  fmt::format("server speaks versions 1..{}", protocol::kProtocolVersion));
  }
  if (ctx_->tls && hello.device_id != *certificate_id_) {
    return refuse(ErrorCode::kUnauthorized,
                  fmt::format("device id '{}' does not match the certificate's '{}'",
                              hello.device_id, *certificate_id_));
  }
  if (cfg.allowlist && !cfg.allowlist->allows(hello.device_id)) {
    return refuse(ErrorCode::kUnauthorized,
                  fmt::format("device '{}' is not on the allowlist", hello.device_id));
  }
  const std::uint32_t latent = protocol::scheme_bit(protocol::Scheme::kLatent);
  if ((hello.schemes & cfg.schemes) == 0) {
    return refuse(ErrorCode::kUnsupportedScheme, "no scheme in common with the server");
  }
  if ((hello.schemes & latent) != 0 && (cfg.schemes & latent) != 0) {
    const auto model = cfg.models.find(hello.model_id);
    if (!model) {
      return refuse(ErrorCode::kUnknownModel,
                    truncate(fmt::format("model {:#018x} is not held by this server (it holds {})",
                                         hello.model_id, cfg.models.describe()),
                             protocol::kMaxReasonLength));
    }
    if (model->latent_channels != hello.latent_channels || model->downsample != hello.downsample) {
      return refuse(ErrorCode::kUnknownModel,
                    fmt::format("model {:#018x} has {} latent channels and downsampling {}, "
                                "HELLO says {} and {}",
                                hello.model_id, model->latent_channels, model->downsample,
                                hello.latent_channels, hello.downsample));
    }
  }
  switch (ctx_->establish(id_, hello_.device_id)) {
    case Admission::kAdmitted:
      break;
    case Admission::kServerFull:
      return refuse(ErrorCode::kOverloaded,
                    fmt::format("server at its limit of {} sessions", cfg.limits.max_connections));
    case Admission::kDeviceFull:
      return refuse(ErrorCode::kOverloaded,
                    fmt::format("device '{}' already has {} sessions (the limit a device)",
                                hello.device_id, cfg.limits.max_sessions_per_device));
  }
  phase_ = Phase::kActive;
  send(protocol::HelloAck{ErrorCode::kOk, version, cfg.limits.max_payload,
                          static_cast<std::uint32_t>(cfg.limits.idle_timeout.count()), "welcome"});
  arm(Deadline::kIdle, cfg.limits.idle_timeout);
  spdlog::info("{}: accepted (model {:#018x}, schemes {:#x})", who(), hello.model_id,
               hello.schemes);
}

template <class Stream>
void Session<Stream>::refuse(ErrorCode code, std::string reason) {
  ++ctx_->metrics->connections_refused;
  spdlog::warn("{}: HELLO refused ({}): {}", who(), protocol::to_string(code), reason);
  phase_ = Phase::kClosing;
  close_after_write_ = true;
  send(protocol::HelloAck{code, 0, 0, 0, truncate(std::move(reason), protocol::kMaxReasonLength)});
}

template <class Stream>
void Session<Stream>::on_frame(std::uint32_t seq, const protocol::FrameView& frame) {
  const auto bit = protocol::scheme_bit(frame.scheme);
  if ((hello_.schemes & bit) == 0 || (ctx_->config.schemes & bit) == 0) {
    return protocol_error(
        ErrorCode::kUnsupportedScheme,
        fmt::format("scheme {} not agreed in HELLO", static_cast<unsigned>(frame.scheme)));
  }
  // The latent's shape (channels included) is checked once, by the processor's LatentDecoder,
  // before it allocates; a wrong one comes back as a failed frame (bad_field) like any other.
  ctx_->metrics->frame_in(hello_.device_id);
  ++in_flight_;
  // The one copy of the frame's bytes on the server: out of the read buffer into the job, which
  // outlives it (the parser itself copies nothing).
  FrameJob job{id_,         hello_.device_id, seq, hello_.model_id, protocol::to_owned(frame),
               Clock::now()};
  const auto received = job.received;
  ctx_->processor->submit(
      std::move(job), [self = this->shared_from_this(), seq, received](FrameOutcome outcome) {
        asio::post(self->stream_.get_executor(),
                   [self, seq, received, outcome = std::move(outcome)]() mutable {
                     self->on_outcome(seq, received, std::move(outcome));
                   });
      });
}

template <class Stream>
void Session<Stream>::on_outcome(std::uint32_t seq, Clock::time_point received,
                                 FrameOutcome&& outcome) {
  --in_flight_;
  auto& m = *ctx_->metrics;
  switch (outcome.status) {
    case FrameOutcome::Status::kDone:
      if (phase_ < Phase::kClosing) {
        outcome.grasps.frame_seq = seq;
        send(std::move(outcome.grasps));
        m.frame_done(hello_.device_id);
        m.total_seconds.observe(std::chrono::duration<double>(Clock::now() - received).count());
      }
      break;
    case FrameOutcome::Status::kDropped:
      m.frame_dropped(hello_.device_id);
      break;
    case FrameOutcome::Status::kExpired:
      m.frame_expired(hello_.device_id);
      break;
    case FrameOutcome::Status::kFailed:
      m.frame_failed(hello_.device_id);
      if (phase_ < Phase::kClosing) {
        return protocol_error(outcome.error, fmt::format("frame {}: {}", seq, outcome.detail));
      }
      break;
  }
  maybe_finish_drain();
}

template <class Stream>
void Session<Stream>::protocol_error(ErrorCode code, std::string text) {
  if (phase_ >= Phase::kClosing) return;
  ++ctx_->metrics->protocol_errors;
  spdlog::warn("{}: ERROR {}: {}", who(), protocol::to_string(code), text);
  phase_ = Phase::kClosing;
  close_after_write_ = true;
  send(protocol::Error{code, truncate(std::move(text), protocol::kMaxErrorTextLength)});
}

template <class Stream>
void Session<Stream>::drain() {
  asio::post(stream_.get_executor(), [self = this->shared_from_this()] {
    if (self->phase_ == Phase::kActive) return self->begin_drain(ErrorCode::kShuttingDown);
    if (self->phase_ < Phase::kActive) self->close_now();
  });
}

template <class Stream>
void Session<Stream>::displace(std::string reason) {
  asio::post(stream_.get_executor(), [self = this->shared_from_this(), r = std::move(reason)] {
    if (self->phase_ < Phase::kActive) {
      self->warn_unauthenticated("{}: closed unauthenticated to admit a newer connection",
                                 self->who());
      return self->close_now();
    }
    spdlog::warn("{}: {}", self->who(), r);
    self->protocol_error(ErrorCode::kOverloaded, r);
  });
}

template <class Stream>
void Session<Stream>::begin_drain(ErrorCode reason) {
  phase_ = Phase::kDraining;
  drain_reason_ = reason;
  arm(Deadline::kDrain, ctx_->config.limits.drain_timeout);
  maybe_finish_drain();
}

template <class Stream>
void Session<Stream>::maybe_finish_drain() {
  if (phase_ != Phase::kDraining || in_flight_ != 0) return;
  phase_ = Phase::kClosing;
  close_after_write_ = true;
  send(protocol::Bye{drain_reason_});
  spdlog::info("{}: drained, BYE sent", who());
}

template <class Stream>
void Session<Stream>::send(protocol::Message message) {
  std::vector<std::uint8_t> bytes;
  try {
    protocol::encode(protocol::Envelope{++out_seq_, std::move(message)}, bytes);
  } catch (const std::exception& e) {
    // A message this server cannot encode is its own bug, not the robot's: log it and close
    // this one connection. Nothing may escape an Asio handler (it would end io.run()).
    spdlog::error("{}: cannot send: {}", who(), e.what());
    return close_now();
  }
  outgoing_.push_back(std::move(bytes));
  if (!writing_) do_write();
}

template <class Stream>
void Session<Stream>::do_write() {
  writing_ = true;
  asio::async_write(stream_, asio::buffer(outgoing_.front()),
                    [self = this->shared_from_this()](const boost::system::error_code& ec,
                                                      std::size_t) { self->on_write(ec); });
}

template <class Stream>
void Session<Stream>::on_write(const boost::system::error_code& ec) {
  writing_ = false;
  if (phase_ == Phase::kClosed) return;
  if (ec) return fail(ec, "write");
  outgoing_.pop_front();
  // Answers still reaching the robot are activity: a slow reader is not idle.
  if (phase_ == Phase::kActive) arm(Deadline::kIdle, ctx_->config.limits.idle_timeout);
  if (!outgoing_.empty()) return do_write();
  if (close_after_write_) return close_now();
  do_read();  // resumes reading if the queue had paused it
}

template <class Stream>
void Session<Stream>::arm(Deadline which, std::chrono::milliseconds after) {
  // The generation tells a stale expiry (already queued when the timer was re-armed) from a live
  // one; operation_aborted alone misses that race.
  const auto generation = ++timer_generation_;
  if (after.count() <= 0) {
    timer_.cancel();
    return;
  }
  timer_.expires_after(after);
  timer_.async_wait(
      [self = this->shared_from_this(), which, generation](const boost::system::error_code& ec) {
        if (ec || generation != self->timer_generation_) return;
        self->on_deadline(which);
      });
}

template <class Stream>
void Session<Stream>::on_deadline(Deadline which) {
  switch (which) {
    case Deadline::kHandshake:
      if (phase_ == Phase::kHandshake) {
        ++ctx_->metrics->connections_refused;
        warn_unauthenticated("{}: TLS handshake timed out", who());
        return close_now();
      }
      if (phase_ == Phase::kAwaitHello)
        return protocol_error(ErrorCode::kTimeout, "no HELLO in time");
      return;
    case Deadline::kIdle:
      if (phase_ != Phase::kActive) return;
      // Frames in flight or an answer being written: the session is busy, not idle.
      if (in_flight_ > 0 || writing_) return arm(Deadline::kIdle, ctx_->config.limits.idle_timeout);
      return protocol_error(ErrorCode::kTimeout, "idle timeout");
    case Deadline::kDrain:
      spdlog::warn("{}: drain timed out with {} frames in flight", who(), in_flight_);
      return close_now();
  }
}

template <class Stream>
void Session<Stream>::fail(const boost::system::error_code& ec, const char* what) {
  if (!is_aborted(ec) && ec != asio::error::eof && ec != asio::ssl::error::stream_truncated) {
    spdlog::info("{}: {}: {}", who(), what, ec.message());
  } else {
    spdlog::debug("{}: {}: {}", who(), what, ec.message());
  }
  close_now();
}

template <class Stream>
template <class... Args>
void Session<Stream>::warn_unauthenticated(fmt::format_string<Args...> format, Args&&... args) {
  const auto held_back = ctx_->unauthenticated_log.admit();
  if (!held_back) return;
  const auto line = fmt::format(format, std::forward<Args>(args)...);
  if (*held_back == 0) return spdlog::warn("{}", line);
  spdlog::warn("{} ({} similar lines about unauthenticated peers held back)", line, *held_back);
}

template <class Stream>
void Session<Stream>::close_now() {
  if (phase_ == Phase::kClosed) return;
  phase_ = Phase::kClosed;
  ++timer_generation_;
  timer_.cancel();
  // No TLS close_notify round trip: a peer that never answers it would hold the slot. Robots
  // treat EOF after BYE or ERROR as the orderly end. Pending operations complete with errors
  // and release their references to this session.
  boost::system::error_code ignored;
  socket().shutdown(tcp::socket::shutdown_both, ignored);
  socket().close(ignored);
}

template class Session<TlsStream>;
template class Session<PlainStream>;

}  // namespace edgegrasp::server::net
