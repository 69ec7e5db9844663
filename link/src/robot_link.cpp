#include "edgegrasp/link/robot_link.hpp"

#include <utility>  // std::exchange, before Asio: its awaitable.hpp needs it

#include <algorithm>
#include <atomic>
#include <boost/asio/co_spawn.hpp>
#include <boost/asio/connect.hpp>
#include <boost/asio/detached.hpp>
#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/post.hpp>
#include <boost/asio/redirect_error.hpp>
#include <boost/asio/ssl.hpp>
#include <boost/asio/steady_timer.hpp>
#include <boost/asio/use_awaitable.hpp>
#include <boost/asio/write.hpp>
#include <condition_variable>
#include <cstddef>
#include <mutex>
#include <random>
#include <stdexcept>
#include <thread>
#include <variant>
#include <vector>

#include "edgegrasp/protocol/encoder.hpp"
#include "edgegrasp/protocol/parser.hpp"

namespace edgegrasp::link {

namespace asio = boost::asio;
using asio::awaitable;
using asio::use_awaitable;
using tcp = asio::ip::tcp;
using TlsStream = asio::ssl::stream<tcp::socket>;

namespace {

std::uint64_t steady_us(Clock::time_point t) {
  return static_cast<std::uint64_t>(
      std::chrono::duration_cast<std::chrono::microseconds>(t.time_since_epoch()).count());
}

// A borrowed view of an owning FRAME (the send slots hold owning frames).
protocol::FrameView frame_view(const protocol::Frame& f) {
  protocol::FrameView v;
  v.capture_us = f.capture_us;
  v.scheme = f.scheme;
  v.channels = f.channels;
  v.height = f.height;
  v.width = f.width;
  v.image_height = f.image_height;
  v.image_width = f.image_width;
  v.scale = f.scale;
  v.zero_point = f.zero_point;
  v.data = f.data;
  return v;
}

// Memory for the one wake-up handler that can be posted at a time (RobotLink::send posts only
// when none is pending): Asio takes a handler's memory from its associated allocator, and the
// default one calls operator new on a thread that does not run the io_context. A second request
// while the block is taken, or one too big for it, falls back to operator new.
class HandlerBlock {
 public:
  void* allocate(std::size_t bytes, std::size_t align) {
    if (bytes <= sizeof(storage_) && align <= alignof(std::max_align_t) &&
        !in_use_.exchange(true, std::memory_order_acquire)) {
      return storage_;
    }
    return ::operator new(bytes);
  }
  void deallocate(void* p) noexcept {
    if (p == static_cast<void*>(storage_)) {
      in_use_.store(false, std::memory_order_release);
    } else {
      ::operator delete(p);
    }
  }

 private:
  alignas(std::max_align_t) std::byte storage_[256];
  std::atomic<bool> in_use_{false};
};

template <class T>
struct BlockAllocator {
  using value_type = T;
  explicit BlockAllocator(HandlerBlock* b) noexcept : block(b) {}
  template <class U>
  BlockAllocator(const BlockAllocator<U>& other) noexcept : block(other.block) {}  // NOLINT
  T* allocate(std::size_t n) { return static_cast<T*>(block->allocate(n * sizeof(T), alignof(T))); }
  void deallocate(T* p, std::size_t) noexcept { block->deallocate(p); }
  friend bool operator==(const BlockAllocator& a, const BlockAllocator& b) noexcept {
    return a.block == b.block;
  }
  HandlerBlock* block;
};

// A FIFO of events in one buffer that keeps its capacity (it doubles when full, which only a
// caller that stops reading events makes happen): no allocation per event, unlike a deque.
class EventRing {
 public:
  explicit EventRing(std::size_t capacity) : buf_(capacity) {}
  bool empty() const { return count_ == 0; }
  void push_back(LinkEvent&& e) {
    if (count_ == buf_.size()) {
      std::vector<LinkEvent> bigger(buf_.size() * 2);
      for (std::size_t i = 0; i < count_; ++i) {
        bigger[i] = std::move(buf_[(head_ + i) % buf_.size()]);
      }
      buf_ = std::move(bigger);
      head_ = 0;
    }
    buf_[(head_ + count_) % buf_.size()] = std::move(e);
    ++count_;
  }
  LinkEvent pop_front() {
    LinkEvent e = std::move(buf_[head_]);
    head_ = (head_ + 1) % buf_.size();
    --count_;
    return e;
  }

 private:
  std::vector<LinkEvent> buf_;
  std::size_t head_ = 0, count_ = 0;
};

// Why a connection ended, for the kDisconnected event and the log.
class ConnectionEnded : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace

// One connection: its socket, its queue of frames waiting to be written, and the table from the
// wire sequence numbers it used back to the frames (both reserved when the connection is made).
// Shared by the connection's reader, writer and pinger coroutines; a new connection gets a new
// Session, so a coroutine of an old one can never touch the next one's state.
struct Session {
  Session(asio::io_context& io, asio::ssl::context* tls_ctx, std::size_t max_frames)
      : wake(io), deadline(io) {
    queue.reserve(max_frames + 2);  // the frames, one PING, BYE
    in_flight.reserve(64);          // grows only while a server holds back more answers
    if (tls_ctx != nullptr) {
      tls = std::make_unique<TlsStream>(io, *tls_ctx);
    } else {
      plain = std::make_unique<tcp::socket>(io);
    }
  }
  tcp::socket& socket() { return tls ? tls->next_layer() : *plain; }

  template <class Buffers>
  awaitable<std::size_t> write(const Buffers& buffers) {
    if (tls) co_return co_await asio::async_write(*tls, buffers, use_awaitable);
    co_return co_await asio::async_write(*plain, buffers, use_awaitable);
  }
  template <class Buffer>
  awaitable<std::size_t> read_some(const Buffer& buffer) {
    if (tls) co_return co_await tls->async_read_some(buffer, use_awaitable);
    co_return co_await plain->async_read_some(buffer, use_awaitable);
  }
  void close() {
    open = false;
    boost::system::error_code ignored;
    socket().shutdown(tcp::socket::shutdown_both, ignored);
    socket().close(ignored);
    wake.cancel();
    deadline.cancel();
  }

  enum class Kind : std::uint8_t { kFrame, kPing, kBye };
  struct Outgoing {
    FrameId frame = 0;  // 0: a control message (PING, BYE)
    Kind kind = Kind::kFrame;
    std::uint32_t slot = 0;     // kFrame: the send slot holding the frame
    std::uint64_t ping_us = 0;  // kPing
  };

  std::unique_ptr<TlsStream> tls;
  std::unique_ptr<tcp::socket> plain;
  asio::steady_timer wake;      // the writer sleeps on it until something is queued
  asio::steady_timer deadline;  // connect/handshake deadline, then the silence watchdog
  std::vector<Outgoing> queue;  // oldest first; never above its reserved size
  std::vector<std::pair<std::uint32_t, FrameId>> in_flight;  // seq -> frame, seq increasing
  std::uint64_t epoch = 0;
  bool open = true;
  bool bye_received = false;
  Clock::time_point last_rx{};    // the last sign of life: a byte received, or our data ACKed
  std::uint64_t bytes_acked = 0;  // TCP_INFO's, at the last check
};

struct RobotLink::Impl {
  explicit Impl(LinkOptions o)
      : options(std::move(o)),
        tls_ctx(options.tls
                    ? std::optional<asio::ssl::context>(make_client_tls_context(*options.tls))
                    : std::nullopt),
        backoff(options.backoff,
                options.jitter_seed != 0 ? options.jitter_seed : std::random_device{}()),
        reconnect_timer(io) {
    const std::size_t n = 2 * std::max<std::size_t>(options.max_queued_frames, 1) + 1;
    slots.resize(n);
    free_slots.reserve(n);
    for (std::uint32_t i = 0; i < n; ++i) {
      slots[i].data.reserve(options.frame_slot_bytes);
      free_slots.push_back(static_cast<std::uint32_t>(n - 1 - i));
    }
    submitted.reserve(4 * n);
  }

  // The wake-up handler send() posts: its memory is `handler_block`.
  struct Drain {
    using allocator_type = BlockAllocator<void>;
    allocator_type get_allocator() const noexcept { return allocator_type(&d->handler_block); }
    void operator()() const { d->drain(); }
    Impl* d;
  };
  static constexpr std::uint32_t kNoSlot = 0xFFFFFFFFu;
  struct Submitted {
    FrameId frame = 0;
    std::uint64_t epoch = 0;
    std::uint32_t slot = kNoSlot;  // kNoSlot: superseded while waiting, its slot reused
  };

  LinkOptions options;
  std::optional<asio::ssl::context> tls_ctx;  // outlives io: the streams in io's frames use it
  // Outlive io too: a wake-up still queued in io when it is destroyed frees its memory here.
  // Slots: 2 x max_queued_frames + 1 frames with their bytes. A slot is free, or holds a frame
  // submitted by send() and not yet taken by the I/O thread, or one in a session's queue (at most
  // max_queued_frames); the I/O thread frees it once the frame is encoded for the wire. So send()
  // always finds a free slot or the oldest submitted frame's, which is superseded anyway.
  HandlerBlock handler_block;
  std::atomic<bool> wake_posted{false};
  std::vector<protocol::Frame> slots;     // contents: the owner of the slot's index only
  std::vector<std::uint32_t> free_slots;  // guarded by mutex
  std::vector<Submitted> submitted;       // guarded by mutex; send order
  asio::io_context io;
  Backoff backoff;
  std::uint32_t failed_in_a_row = 0;  // I/O thread only
  asio::steady_timer reconnect_timer;
  std::thread thread;

  // I/O thread only.
  std::shared_ptr<Session> session;
  std::uint32_t seq = 0;  // the last wire seq used; increasing over every connection
  bool stopping = false;

  // Shared with the caller's thread.
  mutable std::mutex mutex;
  std::condition_variable cv;
  EventRing events{64};
  bool is_connected = false;
  std::uint64_t current_epoch = 0;
  std::uint32_t server_max_payload = 0;
  FrameId next_frame = 0;
  LinkStats stats;
  bool closed = false;

  void emit(LinkEvent e) {
    e.at = Clock::now();
    {
      std::lock_guard lock(mutex);
      events.push_back(std::move(e));
    }
    cv.notify_one();
  }
  void drop(FrameId frame, std::uint64_t epoch, std::string why) {
    {
      std::lock_guard lock(mutex);
      ++stats.frames_dropped;
    }
    LinkEvent e;
    e.kind = LinkEvent::Kind::kDropped;
    e.frame = frame;
    e.epoch = epoch;
    e.detail = std::move(why);
    emit(std::move(e));
  }

  // ---- send slots (mutex held) ----

  std::uint32_t take_slot() {
    if (!free_slots.empty()) {
      const auto slot = free_slots.back();
      free_slots.pop_back();
      return slot;
    }
    for (auto& waiting : submitted) {
      if (waiting.slot != kNoSlot) return std::exchange(waiting.slot, kNoSlot);
    }
    throw std::logic_error("RobotLink: no send slot");  // impossible by the count above
  }
  void release_slot(std::uint32_t slot) {
    std::lock_guard lock(mutex);
    free_slots.push_back(slot);
  }

  // ---- I/O thread ----

  // Moves what send() submitted into the session's queue, in send order.
  void drain() {
    wake_posted.store(false);  // a send() from now on posts again
    for (;;) {
      Submitted next;
      {
        std::lock_guard lock(mutex);
        if (submitted.empty()) return;
        next = submitted.front();
        submitted.erase(submitted.begin());
      }
      if (next.slot == kNoSlot) {
        drop(next.frame, next.epoch, "superseded by a newer frame before the uplink took it");
      } else {
        queue_frame(next);
      }
    }
  }

  awaitable<void> run() {
    while (!stopping) {
      std::string why;
      try {
        co_await connect_once();
        why = "server closed the connection";
      } catch (const std::exception& e) {
        why = e.what();
      }
      const bool was_up = end_session(why);
      if (stopping) break;
      const auto delay = backoff.next();
      if (was_up) {
        failed_in_a_row = 0;
      } else {
        {
          std::lock_guard lock(mutex);
          ++stats.failures;
        }
        // A robot that cannot reach its server says so, once per attempt (the back-off bounds
        // the rate), with the reason: refused, unreachable, TLS or HELLO refusal.
        LinkEvent e;
        e.kind = LinkEvent::Kind::kConnectFailed;
        e.detail = why;
        e.attempt = ++failed_in_a_row;
        e.retry_in = delay;
        emit(std::move(e));
      }
      reconnect_timer.expires_after(delay);
      boost::system::error_code ec;
      co_await reconnect_timer.async_wait(asio::redirect_error(use_awaitable, ec));
    }
  }

  // Closes the session, fails its queued frames, reports the disconnect; true when it had been
  // accepted (HELLO_ACK), i.e. it was a connection that worked, not a failed attempt.
  bool end_session(const std::string& why) {
    auto s = std::exchange(session, nullptr);
    if (!s) return false;
    s->close();
    bool was_up = false;
    {
      std::lock_guard lock(mutex);
      was_up = is_connected && current_epoch == s->epoch && s->epoch != 0;
      is_connected = false;
      if (was_up) ++stats.failures;
    }
    for (auto& out : s->queue) {
      if (out.kind != Session::Kind::kFrame) continue;
      release_slot(out.slot);
      drop(out.frame, s->epoch, "connection ended before it was sent");
    }
    s->queue.clear();
    if (was_up) {
      LinkEvent e;
      e.kind = LinkEvent::Kind::kDisconnected;
      e.epoch = s->epoch;
      e.detail = why;
      emit(std::move(e));
    }
    return was_up;
  }

  // A deadline that closes the session's socket (which fails the pending operation) unless it is
  // re-armed or cancelled first.
  void arm_deadline(const std::shared_ptr<Session>& s, std::chrono::milliseconds after) {
    s->deadline.expires_after(after);
    s->deadline.async_wait([w = std::weak_ptr<Session>(s)](const boost::system::error_code& ec) {
      if (ec) return;  // re-armed or cancelled
      if (auto live = w.lock()) live->close();
    });
  }

  awaitable<void> connect_once() {
    auto s = std::make_shared<Session>(io, tls_ctx ? &*tls_ctx : nullptr,
                                       std::max<std::size_t>(options.max_queued_frames, 1));
    session = s;
    arm_deadline(s, options.connect_timeout);
    tcp::resolver resolver(io);
    const std::string port = std::to_string(options.port);
    const auto endpoints = co_await resolver.async_resolve(options.host, port, use_awaitable);
    co_await asio::async_connect(s->socket(), endpoints, use_awaitable);
    s->socket().set_option(tcp::no_delay(true));
    if (s->tls) {
      verify_server_name(*s->tls, options.server_name);
      co_await s->tls->async_handshake(asio::ssl::stream_base::client, use_awaitable);
    }
    std::vector<std::uint8_t> hello_bytes =
        protocol::encode(protocol::Envelope{++seq, protocol::Message{options.hello}});
    co_await s->write(asio::buffer(hello_bytes));

    protocol::Parser parser{protocol::Limits{protocol::kMaxPayloadCeiling}};
    std::vector<std::uint8_t> buf(64 * 1024);
    protocol::HelloAck ack = co_await read_hello_ack(*s, parser, buf);
    if (!s->open) throw ConnectionEnded("closed during HELLO");
    {
      std::lock_guard lock(mutex);
      ++current_epoch;
      s->epoch = current_epoch;
      is_connected = true;
      server_max_payload = ack.max_payload;
      ++stats.connects;
    }
    backoff.reset();
    parser.set_max_payload(protocol::kMaxPayloadCeiling);
    LinkEvent connected;
    connected.kind = LinkEvent::Kind::kConnected;
    connected.epoch = s->epoch;
    connected.ack = ack;
    emit(std::move(connected));

    s->last_rx = Clock::now();
    asio::co_spawn(io, write_loop(s), asio::detached);
    asio::co_spawn(io, ping_loop(s), asio::detached);
    watch_silence(s);
    co_await read_loop(s, parser, buf);
  }

  awaitable<protocol::HelloAck> read_hello_ack(Session& s, protocol::Parser& parser,
                                               std::vector<std::uint8_t>& buf) {
    for (;;) {
      const std::size_t n = co_await s.read_some(asio::buffer(buf));
      std::span<const std::uint8_t> in(buf.data(), n);
      const auto event = parser.next(in);
      if (event.kind == protocol::ParseEvent::Kind::kError) {
        throw ConnectionEnded("corrupt stream from server: " + event.detail);
      }
      if (event.kind == protocol::ParseEvent::Kind::kNeedMore) continue;
      // The server sends nothing else before HELLO_ACK, so nothing after it can be in `in` yet.
      const auto& message = parser.message().message;
      if (const auto* ack = std::get_if<protocol::HelloAckView>(&message)) {
        if (ack->status != protocol::ErrorCode::kOk) {
          throw ConnectionEnded("HELLO refused: " + std::string(protocol::to_string(ack->status)) +
                                ": " + std::string(ack->reason));
        }
        co_return protocol::to_owned(*ack);
      }
      if (const auto* error = std::get_if<protocol::ErrorView>(&message)) {
        throw ConnectionEnded("server sent ERROR " + std::string(protocol::to_string(error->code)) +
                              ": " + std::string(error->text));
      }
      throw ConnectionEnded("expected HELLO_ACK, got " +
                            std::string(protocol::to_string(protocol::type_of(message))));
    }
  }

  void watch_silence(const std::shared_ptr<Session>& s) {
    s->deadline.expires_at(s->last_rx + options.silence_timeout);
    s->deadline.async_wait(
        [this, w = std::weak_ptr<Session>(s)](const boost::system::error_code& ec) {
          if (ec) return;
          auto live = w.lock();
          if (!live || !live->open) return;
          // A congested uplink delays the answers (and the PONGs queued behind our frames),
          // while the server's kernel keeps ACKing what arrives: with our data still queued,
          // ACK progress means the peer is alive. With nothing queued, only the server's own
          // bytes count, so a hung server process is still noticed.
          if (const auto info = read_tcp_info(live->socket().native_handle()); info) {
            if (info->bytes_acked > live->bytes_acked && info->send_queue_bytes > 0) {
              live->last_rx = Clock::now();
            }
            live->bytes_acked = info->bytes_acked;
          }
          if (Clock::now() - live->last_rx >= options.silence_timeout) {
            live->close();  // the reader fails and reports the disconnect
          } else {
            watch_silence(live);
          }
        });
  }

  awaitable<void> read_loop(std::shared_ptr<Session> s, protocol::Parser& parser,
                            std::vector<std::uint8_t>& buf) {
    while (s->open) {
      std::size_t n = 0;
      try {
        n = co_await s->read_some(asio::buffer(buf));
      } catch (const boost::system::system_error& e) {
        if (s->bye_received) co_return;
        if (!s->open)
          throw ConnectionEnded("no answer from the server for " +
                                std::to_string(options.silence_timeout.count()) + " ms");
        throw ConnectionEnded(std::string("read: ") + e.what());
      }
      s->last_rx = Clock::now();
      std::span<const std::uint8_t> in(buf.data(), n);
      while (!in.empty()) {
        const auto event = parser.next(in);
        if (event.kind == protocol::ParseEvent::Kind::kNeedMore) break;
        if (event.kind == protocol::ParseEvent::Kind::kError) {
          throw ConnectionEnded("corrupt stream from server: " + event.detail);
        }
        on_message(*s, parser.message());
        if (s->bye_received) co_return;
      }
    }
  }

  void on_message(Session& s, const protocol::EnvelopeView& envelope) {
    const auto& message = envelope.message;
    if (const auto* grasps = std::get_if<protocol::GraspsView>(&message)) {
      const auto it = std::find_if(s.in_flight.begin(), s.in_flight.end(),
                                   [&](const auto& f) { return f.first == grasps->frame_seq; });
      if (it == s.in_flight.end()) return;  // not a frame of this connection: never delivered
      LinkEvent e;
      e.kind = LinkEvent::Kind::kGrasps;
      e.epoch = s.epoch;
      e.frame = it->second;
      e.seq = grasps->frame_seq;
      e.grasps = protocol::to_owned(*grasps);
      // Older frames still in the map were dropped by the server (latest frame wins, SPEC
      // §7.4): they will never be answered, so say so now rather than let the robot wait.
      for (auto older = s.in_flight.begin(); older != it; ++older) {
        drop(older->second, s.epoch, "superseded on the server by a newer frame (latest wins)");
      }
      s.in_flight.erase(s.in_flight.begin(), std::next(it));
      emit(std::move(e));
    } else if (const auto* pong = std::get_if<protocol::Pong>(&message)) {
      LinkEvent e;
      e.kind = LinkEvent::Kind::kRtt;
      e.epoch = s.epoch;
      const auto now_us = steady_us(Clock::now());
      e.rtt = std::chrono::microseconds(now_us >= pong->echo_us ? now_us - pong->echo_us : 0);
      e.tcp = read_tcp_info(s.socket().native_handle());
      emit(std::move(e));
    } else if (const auto* error = std::get_if<protocol::ErrorView>(&message)) {
      LinkEvent e;
      e.kind = LinkEvent::Kind::kServerError;
      e.epoch = s.epoch;
      e.detail = std::string(protocol::to_string(error->code)) + ": " + std::string(error->text);
      emit(std::move(e));
      throw ConnectionEnded("server sent ERROR " + e.detail);
    } else if (std::holds_alternative<protocol::Bye>(message)) {
      s.bye_received = true;
    }
    // HELLO_ACK twice, FRAME, HELLO or PING from a server: ignored (a server never sends them).
  }

  awaitable<void> write_loop(std::shared_ptr<Session> s) {
    std::vector<std::uint8_t> bytes;
    try {
      while (s->open) {
        if (s->queue.empty()) {
          s->wake.expires_at(Clock::time_point::max());
          boost::system::error_code ec;
          co_await s->wake.async_wait(asio::redirect_error(use_awaitable, ec));
          continue;
        }
        const Session::Outgoing out = s->queue.front();
        s->queue.erase(s->queue.begin());
        const std::uint32_t wire_seq = ++seq;
        const bool is_frame = out.kind == Session::Kind::kFrame;
        const bool is_bye = out.kind == Session::Kind::kBye;
        bytes.clear();
        if (is_frame) {
          s->in_flight.emplace_back(wire_seq, out.frame);
          try {
            protocol::encode(protocol::EnvelopeView{wire_seq, frame_view(slots[out.slot])}, bytes);
          } catch (...) {
            release_slot(out.slot);
            throw;
          }
          release_slot(out.slot);  // its bytes are in `bytes` now
        } else if (is_bye) {
          protocol::encode(protocol::EnvelopeView{wire_seq, protocol::Bye{}}, bytes);
        } else {
          protocol::encode(protocol::EnvelopeView{wire_seq, protocol::Ping{out.ping_us}}, bytes);
        }
        const auto t0 = Clock::now();
        co_await s->write(asio::buffer(bytes));
        if (is_frame) {
          {
            std::lock_guard lock(mutex);
            ++stats.frames_written;
          }
          LinkEvent e;
          e.kind = LinkEvent::Kind::kWritten;
          e.epoch = s->epoch;
          e.frame = out.frame;
          e.seq = wire_seq;
          e.bytes = bytes.size();
          e.write_time = Clock::now() - t0;
          e.tcp = read_tcp_info(s->socket().native_handle());
          emit(std::move(e));
        }
        if (is_bye) co_return;  // nothing may follow BYE
      }
    } catch (const std::exception&) {
      s->close();  // the reader reports why
    }
  }

  awaitable<void> ping_loop(std::shared_ptr<Session> s) {
    asio::steady_timer timer(io);
    while (s->open) {
      // One PING at a time in the queue: a stalled uplink must not pile them up.
      const bool ping_waiting = std::any_of(s->queue.begin(), s->queue.end(), [](const auto& o) {
        return o.kind == Session::Kind::kPing;
      });
      if (!ping_waiting) {
        s->queue.push_back({0, Session::Kind::kPing, 0, steady_us(Clock::now())});
        s->wake.cancel();
      }
      timer.expires_after(options.ping_period);
      boost::system::error_code ec;
      co_await timer.async_wait(asio::redirect_error(use_awaitable, ec));
    }
  }

  void queue_frame(const Submitted& f) {
    auto s = session;
    if (!s || !s->open || s->epoch != f.epoch || stopping) {
      release_slot(f.slot);
      drop(f.frame, f.epoch, "connection ended before it was sent");
      return;
    }
    std::size_t waiting = 0;
    for (const auto& out : s->queue) waiting += out.kind == Session::Kind::kFrame ? 1 : 0;
    if (waiting >= options.max_queued_frames) {
      for (auto it = s->queue.begin(); it != s->queue.end(); ++it) {
        if (it->kind == Session::Kind::kFrame) {
          const FrameId superseded = it->frame;
          release_slot(it->slot);
          s->queue.erase(it);
          drop(superseded, f.epoch, "superseded by a newer frame before the uplink took it");
          break;
        }
      }
    }
    s->queue.push_back({f.frame, Session::Kind::kFrame, f.slot, 0});
    s->wake.cancel();
  }
};

RobotLink::RobotLink(LinkOptions options) : impl_(std::make_unique<Impl>(std::move(options))) {
  asio::co_spawn(impl_->io, impl_->run(), asio::detached);
  impl_->thread = std::thread([d = impl_.get()] { d->io.run(); });
}

RobotLink::~RobotLink() {
  close(std::chrono::milliseconds(0));
}

std::optional<FrameId> RobotLink::send(const protocol::FrameView& frame) {
  auto& d = *impl_;
  FrameId id = 0;
  std::uint64_t epoch = 0;
  std::uint32_t slot = 0;
  {
    std::lock_guard lock(d.mutex);
    if (!d.is_connected || d.closed) return std::nullopt;
    id = ++d.next_frame;
    epoch = d.current_epoch;
    slot = d.take_slot();
  }
  // This thread alone owns the slot now (taken from the free list or from a waiting frame): fill
  // it without holding the lock. assign() keeps the buffer's capacity.
  auto& f = d.slots[slot];
  f.capture_us = frame.capture_us;
  f.scheme = frame.scheme;
  f.channels = frame.channels;
  f.height = frame.height;
  f.width = frame.width;
  f.image_height = frame.image_height;
  f.image_width = frame.image_width;
  f.scale = frame.scale;
  f.zero_point = frame.zero_point;
  f.data.assign(frame.data.begin(), frame.data.end());
  {
    std::lock_guard lock(d.mutex);
    d.submitted.push_back({id, epoch, slot});
  }
  if (!d.wake_posted.exchange(true)) asio::post(d.io, Impl::Drain{&d});
  return id;
}

std::optional<FrameId> RobotLink::send(const protocol::Frame& frame) {
  return send(frame_view(frame));
}

std::optional<LinkEvent> RobotLink::next_event(std::chrono::milliseconds timeout) {
  auto& d = *impl_;
  std::unique_lock lock(d.mutex);
  const auto until = Clock::now() + timeout;
  for (;;) {
    while (!d.events.empty()) {
      LinkEvent e = d.events.pop_front();
      const bool answer = e.kind == LinkEvent::Kind::kGrasps;
      if (answer && e.epoch != d.current_epoch) {
        ++d.stats.stale_answers;
        continue;
      }
      return e;
    }
    if (d.cv.wait_until(lock, until) == std::cv_status::timeout && d.events.empty()) {
      return std::nullopt;
    }
  }
}

bool RobotLink::connected() const {
  std::lock_guard lock(impl_->mutex);
  return impl_->is_connected;
}

std::uint64_t RobotLink::epoch() const {
  std::lock_guard lock(impl_->mutex);
  return impl_->current_epoch;
}

std::uint32_t RobotLink::max_payload() const {
  std::lock_guard lock(impl_->mutex);
  return impl_->server_max_payload;
}

LinkStats RobotLink::stats() const {
  std::lock_guard lock(impl_->mutex);
  return impl_->stats;
}

void RobotLink::close(std::chrono::milliseconds drain) {
  auto& d = *impl_;
  {
    std::lock_guard lock(d.mutex);
    if (d.closed) return;
    d.closed = true;
  }
  asio::post(d.io, [&d, drain] {
    d.stopping = true;
    d.reconnect_timer.cancel();
    auto s = d.session;
    bool up = false;
    {
      std::lock_guard lock(d.mutex);
      up = d.is_connected;
    }
    if (!s || !s->open || !up || drain.count() <= 0) {
      d.end_session("closed by the robot");
      d.io.stop();
      return;
    }
    // BYE goes after every queued frame; the server answers them, says BYE and closes.
    s->queue.push_back({0, Session::Kind::kBye, 0, 0});
    s->wake.cancel();
    s->deadline.expires_after(drain);
    s->deadline.async_wait([&d](const boost::system::error_code&) {
      d.end_session("closed by the robot");
      d.io.stop();
    });
  });
  if (d.thread.joinable()) d.thread.join();
}

}  // namespace edgegrasp::link
