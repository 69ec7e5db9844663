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
#include <mutex>
#include <thread>

#include "edgegrasp/protocol/encoder.hpp"
#include "edgegrasp/protocol/parser.hpp"
#include "edgegrasp/server/infer/codec_model.hpp"
#include "edgegrasp/server/net/tls_config.hpp"

namespace asio = boost::asio;
namespace ep = edgegrasp::protocol;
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

awaitable<void> robot(Shared& s, int index, asio::ssl::context& tls) {
  auto executor = co_await asio::this_coro::executor;
  const auto& device = s.devices[static_cast<std::size_t>(index) % s.devices.size()];
  asio::ssl::stream<tcp::socket> stream(executor, tls);
  ep::Parser parser(ep::Limits{ep::kMaxPayloadCeiling});
  std::array<std::uint8_t, 16384> buf{};
  std::map<std::uint32_t, Clock::time_point> in_flight;
  std::uint64_t local_errors = 0;
  std::vector<double> lat;
  std::uint64_t sent = 0, answered = 0;
  try {
    tcp::resolver resolver(executor);
    const auto eps =
        co_await resolver.async_resolve(s.o.host, std::to_string(s.o.port), use_awaitable);
    co_await asio::async_connect(stream.next_layer(), eps, use_awaitable);
    stream.next_layer().set_option(tcp::no_delay(true));
    co_await stream.async_handshake(asio::ssl::stream_base::client, use_awaitable);
    std::uint32_t seq = 0;
    auto hello = s.hello_template;
    hello.device_id = device;
    co_await asio::async_write(stream, asio::buffer(ep::encode({++seq, hello})), use_awaitable);

    // One reader and one writer on the same (implicit, single-threaded per robot) strand.
    bool done = false, accepted = false;
    asio::steady_timer wake(executor);
    auto reader = [&]() -> awaitable<void> {
      try {
        while (!done) {
          const auto n = co_await stream.async_read_some(asio::buffer(buf), use_awaitable);
          std::span<const std::uint8_t> in(buf.data(), n);
          while (!in.empty()) {
            auto ev = parser.next(in);
            if (ev.kind == ep::ParseEvent::Kind::kNeedMore) break;
            if (ev.kind == ep::ParseEvent::Kind::kError) {
              ++local_errors;
              done = true;
              break;
            }
            auto& m = parser.message().message;
            if (auto* ack = std::get_if<ep::HelloAck>(&m)) {
              accepted = ack->status == ep::ErrorCode::kOk;
              if (!accepted) {
                ++local_errors;
                done = true;
              }
            } else if (auto* g = std::get_if<ep::Grasps>(&m)) {
              const auto it = in_flight.find(g->frame_seq);
              if (it != in_flight.end()) {
                lat.push_back(
                    std::chrono::duration<double, std::milli>(Clock::now() - it->second).count());
                in_flight.erase(in_flight.begin(), std::next(it));  // older ones were dropped
                ++answered;
              }
            } else if (std::holds_alternative<ep::Error>(m)) {
              ++local_errors;
              done = true;
            } else if (std::holds_alternative<ep::Bye>(m)) {
              done = true;
            }
            wake.cancel();
          }
        }
      } catch (const std::exception&) {
        done = true;
      }
      wake.cancel();
    };
    asio::co_spawn(executor, reader(), asio::detached);
    while (!accepted && !done) {
      wake.expires_after(std::chrono::seconds(10));
      boost::system::error_code ec;
      co_await wake.async_wait(asio::redirect_error(use_awaitable, ec));
    }
    const auto period =
        std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(1.0 / s.o.fps));
    auto next = Clock::now();
    while (!done && Clock::now() < s.stop_at) {
      if (s.o.closed_loop && !in_flight.empty()) {
        wake.expires_at(s.stop_at);
      } else {
        const auto this_seq = ++seq;
        in_flight[this_seq] = Clock::now();
        ++sent;
        co_await asio::async_write(stream, asio::buffer(ep::encode({this_seq, s.frame})),
                                   use_awaitable);
        if (s.o.closed_loop) continue;
        next += period;
        wake.expires_at(next);
      }
      boost::system::error_code ec;
      co_await wake.async_wait(asio::redirect_error(use_awaitable, ec));
    }
    if (!done) {
      co_await asio::async_write(stream, asio::buffer(ep::encode({++seq, ep::Bye{}})),
                                 use_awaitable);
      const auto give_up = Clock::now() + std::chrono::seconds(20);
      while (!done && Clock::now() < give_up) {
        wake.expires_after(std::chrono::milliseconds(100));
        boost::system::error_code ec;
        co_await wake.async_wait(asio::redirect_error(use_awaitable, ec));
      }
    }
    boost::system::error_code ignored;
    stream.next_layer().close(ignored);
  } catch (const std::exception& e) {
    const std::lock_guard lock(s.stats.mutex);
    ++s.stats.connect_failures;
    fmt::print(stderr, "robot {} ({}): {}\n", index, device, e.what());
  }
  const std::lock_guard lock(s.stats.mutex);
  s.stats.latency_ms.insert(s.stats.latency_ms.end(), lat.begin(), lat.end());
  s.stats.sent += sent;
  s.stats.answered += answered;
  s.stats.errors += local_errors;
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
  const auto model = edgegrasp::server::infer::load_codec_model(o.egm);
  std::ifstream lf(o.latent, std::ios::binary);
  s.frame.data.assign(std::istreambuf_iterator<char>(lf), std::istreambuf_iterator<char>());
  s.frame.scheme = ep::Scheme::kLatent;
  s.frame.channels = model.latent_channels;
  s.frame.height = static_cast<std::uint16_t>((o.height + model.downsample - 1) / model.downsample);
  s.frame.width = static_cast<std::uint16_t>((o.width + model.downsample - 1) / model.downsample);
  s.frame.image_height = static_cast<std::uint16_t>(o.height);
  s.frame.image_width = static_cast<std::uint16_t>(o.width);
  s.frame.scale = 0.25f;
  s.hello_template.model_id = model.model_id;
  s.hello_template.schemes = ep::scheme_bit(ep::Scheme::kLatent);
  s.hello_template.latent_channels = model.latent_channels;
  s.hello_template.downsample = model.downsample;

  // One TLS context per device certificate.
  std::vector<asio::ssl::context> contexts;
  contexts.reserve(s.devices.size());
  for (const auto& d : s.devices) {
    contexts.push_back(edgegrasp::server::net::make_client_tls_context(
        {o.ca, o.cert_dir + "/" + d + ".crt", o.cert_dir + "/" + d + ".key"}));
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
             o.closed_loop ? "closed-loop" : "open-loop", wall);
  fmt::print("{}: sent {} answered {} dropped {} errors {} connect_failures {}\n", o.label, st.sent,
             st.answered, st.sent - st.answered, st.errors, st.connect_failures);
  fmt::print("{}: throughput {:.2f} frames/s\n", o.label, static_cast<double>(st.answered) / wall);
  fmt::print("{}: latency_ms p50 {:.1f} p95 {:.1f} p99 {:.1f}\n", o.label, p50, p95, p99);
  if (o.server_pid > 0)
    fmt::print("{}: server_peak_rss_mib {:.1f}\n", o.label,
               static_cast<double>(peak_rss_kib(o.server_pid)) / 1024.0);
  return (st.errors == 0 && st.connect_failures == 0) ? 0 : 3;
}
