// edgegrasp-loadgen: K simulated robots over TLS 1.3 (mutual auth), each sending the same real
// latent (made by the edge encoder) at F fps (open loop: latest frame wins on the server) or as
// fast as answers come back (--closed-loop), for a bounded time. Reports throughput, latency
// percentiles (send -> GRASPS received), drops (frames without an answer), protocol errors and
// the server's peak RSS (VmHWM of --server-pid).
//
//   edgegrasp-loadgen --port P --ca CA --cert-dir DIR --devices robot-1,... --egm E.egm
//       --latent F.rans --height 240 --width 320 --robots 8 --fps 2 --seconds 30
// Loopback only: the host must be 127.0.0.1 or ::1.
#include <fmt/format.h>
#include <CLI/CLI.hpp>
#include <boost/asio/co_spawn.hpp>
#include <boost/asio/connect.hpp>
#include <boost/asio/detached.hpp>
#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/redirect_error.hpp>
#include <boost/asio/ssl.hpp>
#include <boost/asio/steady_timer.hpp>
#include <boost/asio/strand.hpp>
#include <boost/asio/use_awaitable.hpp>
#include <boost/asio/write.hpp>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <fstream>
#include <iterator>
#include <map>
#include <memory>
#include <mutex>
#include <thread>

#include "edgegrasp/edge_fw/codec/latent_frame.hpp"
#include "edgegrasp/edge_fw/model/encoder.hpp"
#include "edgegrasp/edge_fw/model/model_loader.hpp"
#include "edgegrasp/link/tls.hpp"
#include "edgegrasp/protocol/encoder.hpp"
#include "edgegrasp/protocol/parser.hpp"

namespace asio = boost::asio;
namespace ep = edgegrasp::protocol;
namespace efw = edgegrasp::edge_fw;
using asio::awaitable;
using asio::use_awaitable;
using tcp = asio::ip::tcp;
using Clock = std::chrono::steady_clock;

namespace {

struct Options {
  std::string host = "127.0.0.1";
  std::uint16_t port = 0;
  std::string ca, cert_dir, devices_csv, egm, latent;
  int height = 240, width = 320;
  int robots = 8;
  double fps = 2.0;
  double seconds = 30.0;
  bool closed_loop = false;
  bool sync = false;
  int server_pid = 0;
  int io_threads = 1;
  std::string label = "run";
};

struct Stats {
  std::mutex mutex;
  std::vector<double> latency_ms;
  std::uint64_t sent = 0, answered = 0, errors = 0, connect_failures = 0;
};

struct Shared {
  Options o;
  ep::Frame frame;
  ep::Hello hello_template;
  std::vector<std::string> devices;
  Stats stats;
  Clock::time_point stop_at;
};

// One robot's connection state. The reader and the writer coroutines share it through a
// shared_ptr, so neither can outlive it; both run on the robot's strand, never at the same time.
struct Robot {
  Robot(asio::any_io_executor ex, asio::ssl::context& tls) : stream(ex, tls), wake(ex) {}
  asio::ssl::stream<tcp::socket> stream;
  asio::steady_timer wake;
  ep::Parser parser{ep::Limits{ep::kMaxPayloadCeiling}};
  std::array<std::uint8_t, 16384> buf{};
  std::map<std::uint32_t, Clock::time_point> in_flight;
  std::vector<double> latency_ms;
  std::uint64_t sent = 0, answered = 0, errors = 0;
  bool done = false, accepted = false;
};

// Handles one parsed message; returns false when the connection is over.
bool on_message(Robot& r, const ep::Message& m) {
  if (const auto* ack = std::get_if<ep::HelloAck>(&m)) {
    r.accepted = ack->status == ep::ErrorCode::kOk;
    if (!r.accepted) ++r.errors;
    return r.accepted;
  }
  if (const auto* g = std::get_if<ep::Grasps>(&m)) {
    const auto it = r.in_flight.find(g->frame_seq);
    if (it != r.in_flight.end()) {
      r.latency_ms.push_back(
          std::chrono::duration<double, std::milli>(Clock::now() - it->second).count());
      r.in_flight.erase(r.in_flight.begin(), std::next(it));  // older ones were dropped
      ++r.answered;
    }
    return true;
  }
  if (std::holds_alternative<ep::Error>(m)) {
    ++r.errors;
    return false;
  }
  return !std::holds_alternative<ep::Bye>(m);
}

awaitable<void> read_loop(std::shared_ptr<Robot> r) {
  try {
    while (!r->done) {
      const auto n = co_await r->stream.async_read_some(asio::buffer(r->buf), use_awaitable);
      std::span<const std::uint8_t> in(r->buf.data(), n);
      while (!in.empty() && !r->done) {
        const auto ev = r->parser.next(in);
        if (ev.kind == ep::ParseEvent::Kind::kNeedMore) break;
        if (ev.kind == ep::ParseEvent::Kind::kError) {
          ++r->errors;
          r->done = true;
        } else if (!on_message(*r, r->parser.message().message)) {
          r->done = true;
        }
      }
      r->wake.cancel();
    }
  } catch (const std::exception&) {
    r->done = true;  // closed by the peer or by the writer at the end of the run
  }
}

// Waits on the robot's timer until `until` or until something cancels it.
awaitable<void> nap(Robot& r, Clock::time_point until) {
  r.wake.expires_at(until);
  boost::system::error_code ec;
  co_await r.wake.async_wait(asio::redirect_error(use_awaitable, ec));
}

awaitable<void> robot(Shared& s, int index, asio::ssl::context& tls) {
  auto executor = co_await asio::this_coro::executor;
  const auto& device = s.devices[static_cast<std::size_t>(index) % s.devices.size()];
  auto r = std::make_shared<Robot>(executor, tls);
  try {
    tcp::resolver resolver(executor);
    // GCC 12 destroys some temporaries of a co_await full-expression twice: every buffer and
    // string an awaited operation uses is a named local here.
    const std::string port = std::to_string(s.o.port);
    const auto eps = co_await resolver.async_resolve(s.o.host, port, use_awaitable);
    co_await asio::async_connect(r->stream.next_layer(), eps, use_awaitable);
    r->stream.next_layer().set_option(tcp::no_delay(true));
    co_await r->stream.async_handshake(asio::ssl::stream_base::client, use_awaitable);
    std::uint32_t seq = 0;
    auto hello = s.hello_template;
    hello.device_id = device;
    const ep::Envelope hello_env{++seq, hello};
    const auto hello_bytes = ep::encode(hello_env);
    co_await asio::async_write(r->stream, asio::buffer(hello_bytes), use_awaitable);

    asio::co_spawn(executor, read_loop(r), [r](const std::exception_ptr&) {
      r->done = true;
      r->wake.cancel();
    });
    const auto hello_deadline = Clock::now() + std::chrono::seconds(10);
    while (!r->accepted && !r->done && Clock::now() < hello_deadline)
      co_await nap(*r, hello_deadline);
    if (!r->accepted && !r->done) {
      ++r->errors;  // no HELLO_ACK in time
      r->done = true;
    }
    const auto period =
        std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(1.0 / s.o.fps));
    // Robots are not synchronised in the field: robot i starts i/K of a period late (open loop
    // only; --sync starts them all at once, the worst case for latency).
    auto next = Clock::now();
    if (!s.o.closed_loop && !s.o.sync) {
      next += std::chrono::duration_cast<Clock::duration>(period * index / s.o.robots);
      while (!r->done && Clock::now() < next) co_await nap(*r, next);
    }
    while (!r->done && Clock::now() < s.stop_at) {
      if (s.o.closed_loop && !r->in_flight.empty()) {
        co_await nap(*r, s.stop_at);  // the reader wakes us when the answer arrives
        continue;
      }
      const auto this_seq = ++seq;
      r->in_flight[this_seq] = Clock::now();
      ++r->sent;
      const auto frame_bytes = ep::encode(ep::Envelope{this_seq, s.frame});
      co_await asio::async_write(r->stream, asio::buffer(frame_bytes), use_awaitable);
      if (s.o.closed_loop) continue;
      next += period;
      // The reader cancels the timer on every answer: sleep again until the frame is due.
      while (!r->done && Clock::now() < next) co_await nap(*r, next);
    }
    if (!r->done) {
      // BYE: the server finishes what it has in flight, answers BYE and closes.
      const auto bye_bytes = ep::encode(ep::Envelope{++seq, ep::Bye{}});
      co_await asio::async_write(r->stream, asio::buffer(bye_bytes), use_awaitable);
      const auto give_up = Clock::now() + std::chrono::seconds(20);
      while (!r->done && Clock::now() < give_up) co_await nap(*r, give_up);
    }
  } catch (const std::exception& e) {
    const std::lock_guard lock(s.stats.mutex);
    ++s.stats.connect_failures;
    fmt::print(stderr, "robot {} ({}): {}\n", index, device, e.what());
  }
  r->done = true;
  boost::system::error_code ignored;
  r->stream.next_layer().close(ignored);  // ends a pending read; the reader holds its own ref
  const std::lock_guard lock(s.stats.mutex);
  s.stats.latency_ms.insert(s.stats.latency_ms.end(), r->latency_ms.begin(), r->latency_ms.end());
  s.stats.sent += r->sent;
  s.stats.answered += r->answered;
  s.stats.errors += r->errors;
}

double percentile(std::vector<double>& v, double p) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const auto i = static_cast<std::size_t>(std::min<double>(
      static_cast<double>(v.size() - 1), p / 100.0 * static_cast<double>(v.size())));
  return v[i];
}

long peak_rss_kib(int pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/status");
  std::string key;
  while (in >> key) {
    if (key == "VmHWM:") {
      long kib = 0;
      in >> kib;
      return kib;
    }
  }
  return -1;
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  CLI::App app{"edgegrasp-loadgen: K robots over TLS against edgegrasp-server (loopback only)"};
  app.add_option("--host", o.host)->check(CLI::IsMember({"127.0.0.1", "::1", "localhost"}));
  app.add_option("--port", o.port)->required();
  app.add_option("--ca", o.ca)->required();
  app.add_option("--cert-dir", o.cert_dir, "folder with DEVICE.crt / DEVICE.key")->required();
  app.add_option("--devices", o.devices_csv,
                 "comma-separated device ids (robots reuse them round-robin)")
      ->required();
  app.add_option("--egm", o.egm, "edge model file (model id, latent shape)")->required();
  app.add_option("--latent", o.latent, "bitstream from edgegrasp-encode")->required();
  app.add_option("--height", o.height);
  app.add_option("--width", o.width);
  app.add_option("--robots", o.robots)->check(CLI::Range(1, 256));
  app.add_option("--fps", o.fps)->check(CLI::Range(0.1, 1000.0));
  app.add_option("--seconds", o.seconds)->check(CLI::Range(0.5, 600.0));
  app.add_flag("--closed-loop", o.closed_loop, "send the next frame when the answer arrives");
  app.add_flag("--sync", o.sync, "open loop: every robot sends at the same instants");
  app.add_option("--server-pid", o.server_pid, "report this process's peak RSS");
  app.add_option("--io-threads", o.io_threads)->check(CLI::Range(1, 8));
  app.add_option("--label", o.label);
  CLI11_PARSE(app, argc, argv);

  Shared s;
  s.o = o;
  for (std::size_t a = 0, b; a <= o.devices_csv.size(); a = b + 1) {
    b = o.devices_csv.find(',', a);
    if (b == std::string::npos) b = o.devices_csv.size();
    if (b > a) s.devices.push_back(o.devices_csv.substr(a, b - a));
  }
  // The robot's side of the model: the edge firmware's loader, and its encoder's plan for the
  // latent shape of this image size.
  std::ifstream mf(o.egm, std::ios::binary);
  const std::vector<std::uint8_t> model_bytes{std::istreambuf_iterator<char>(mf),
                                              std::istreambuf_iterator<char>()};
  const auto loaded = efw::model::load_model(model_bytes);
  if (!loaded.model) {
    fmt::print(stderr, "model {} refused: {}\n", o.egm, loaded.describe());
    return 2;
  }
  const auto& model = *loaded.model;
  std::string err;
  const auto plan =
      efw::model::Encoder::create(model, o.height, o.width, efw::kernels::best_isa(), &err);
  if (!plan) {
    fmt::print(stderr, "cannot plan the encoder for {}x{}: {}\n", o.height, o.width, err);
    return 2;
  }
  std::ifstream lf(o.latent, std::ios::binary);
  const std::vector<std::uint8_t> latent{std::istreambuf_iterator<char>(lf),
                                         std::istreambuf_iterator<char>()};
  s.frame = efw::codec::latent_frame(model, plan->latent_shape(), o.height, o.width, latent);
  s.hello_template.model_id = efw::codec::wire_model_id(model);
  s.hello_template.schemes = ep::scheme_bit(ep::Scheme::kLatent);
  s.hello_template.latent_channels = static_cast<std::uint16_t>(model.latent_channels());
  s.hello_template.downsample = model.downsample;

  // One TLS context per device certificate.
  std::vector<asio::ssl::context> contexts;
  contexts.reserve(s.devices.size());
  for (const auto& d : s.devices) {
    contexts.push_back(edgegrasp::link::make_client_tls_context(
        {o.ca, o.cert_dir + "/" + d + ".crt", o.cert_dir + "/" + d + ".key", ""}));
  }
  asio::io_context io;
  s.stop_at = Clock::now() +
              std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(o.seconds));
  const auto t0 = Clock::now();
  for (int r = 0; r < o.robots; ++r) {
    const auto d = static_cast<std::size_t>(r) % s.devices.size();
    // Each robot on its own strand: its reader and writer never run at the same time.
    asio::co_spawn(asio::make_strand(io), robot(s, r, contexts[d]), asio::detached);
  }
  std::vector<std::thread> threads;
  for (int i = 1; i < o.io_threads; ++i) threads.emplace_back([&] { io.run(); });
  io.run();
  for (auto& t : threads) t.join();
  const double wall = std::chrono::duration<double>(Clock::now() - t0).count();

  auto& st = s.stats;
  const double p50 = percentile(st.latency_ms, 50), p95 = percentile(st.latency_ms, 95),
               p99 = percentile(st.latency_ms, 99);
  fmt::print("{}: robots {} fps {} {} seconds {:.1f}\n", o.label, o.robots, o.fps,
             o.closed_loop ? "closed-loop" : (o.sync ? "open-loop synchronised" : "open-loop"),
             wall);
  fmt::print("{}: sent {} answered {} dropped {} errors {} connect_failures {}\n", o.label, st.sent,
             st.answered, st.sent - st.answered, st.errors, st.connect_failures);
  fmt::print("{}: throughput {:.2f} frames/s\n", o.label, static_cast<double>(st.answered) / wall);
  fmt::print("{}: latency_ms p50 {:.1f} p95 {:.1f} p99 {:.1f}\n", o.label, p50, p95, p99);
  if (o.server_pid > 0)
    fmt::print("{}: server_peak_rss_mib {:.1f}\n", o.label,
               static_cast<double>(peak_rss_kib(o.server_pid)) / 1024.0);
  return (st.errors == 0 && st.connect_failures == 0) ? 0 : 3;
}
