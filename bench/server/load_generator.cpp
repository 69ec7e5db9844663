// edgegrasp-loadgen: K simulated robots over TLS 1.3 (mutual auth), each sending the same real
// latent (made by the edge encoder) at F fps (open loop: latest frame wins on the server) or as
// fast as answers come back (--closed-loop), for a bounded time. Reports throughput, latency
// percentiles (send -> GRASPS received), drops (frames without an answer), protocol errors and
// the server's peak RSS (VmHWM of --server-pid).
//
// Each robot is a link::RobotLink, the robot's own connection library (the edge application and
// the ROS node use the same): HELLO, sequence matching, PING, latest-frame-wins queueing and BYE
// are the real robot's, so the load is what a fleet of robots puts on the server. One thread per
// robot drives its link (256 robots at most).
//
//   edgegrasp-loadgen --port P --ca CA --cert-dir DIR --devices robot-1,... --egm E.egm
//       --latent F.rans --height 240 --width 320 --robots 8 --fps 2 --seconds 30
// Loopback only: the host must be 127.0.0.1 or ::1.
#include <fmt/format.h>

#include <CLI/CLI.hpp>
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
#include "edgegrasp/int8/model/graph_runner.hpp"
#include "edgegrasp/int8/model/model_loader.hpp"
#include "edgegrasp/link/robot_link.hpp"

namespace ep = edgegrasp::protocol;
namespace efw = edgegrasp::edge_fw;
namespace el = edgegrasp::link;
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
  Clock::time_point start, stop_at;
};

// One robot: its link, open or closed loop until stop_at, then BYE once its answers are in.
void robot(Shared& s, int index) {
  const auto& device = s.devices[static_cast<std::size_t>(index) % s.devices.size()];
  el::LinkOptions lo;
  lo.host = s.o.host;
  lo.port = s.o.port;
  lo.tls = el::TlsFiles{s.o.ca, s.o.cert_dir + "/" + device + ".crt",
                        s.o.cert_dir + "/" + device + ".key", ""};
  lo.hello = s.hello_template;
  lo.hello.device_id = device;
  lo.jitter_seed = static_cast<std::uint64_t>(index) + 1;
  el::RobotLink link(lo);

  std::map<el::FrameId, Clock::time_point> in_flight;
  std::vector<double> latency_ms;
  std::uint64_t sent = 0, answered = 0, errors = 0, connect_failures = 0;
  bool connected = false, lost = false;
  const auto handle = [&](const el::LinkEvent& e) {
    using K = el::LinkEvent::Kind;
    switch (e.kind) {
      case K::kConnected:
        connected = true;
        break;
      case K::kConnectFailed:
        ++connect_failures;
        fmt::print(stderr, "robot {} ({}): connect failed: {}\n", index, device, e.detail);
        break;
      case K::kGrasps:
        if (const auto it = in_flight.find(e.frame); it != in_flight.end()) {
          latency_ms.push_back(
              std::chrono::duration<double, std::milli>(e.at - it->second).count());
          in_flight.erase(it);
          ++answered;
        }
        break;
      case K::kDropped:
        in_flight.erase(e.frame);  // superseded: counted as sent, not answered
        break;
      case K::kServerError:
        ++errors;
        fmt::print(stderr, "robot {} ({}): server error: {}\n", index, device, e.detail);
        break;
      case K::kDisconnected:
        ++errors;  // a connection lost mid-run is a failure of the run
        lost = true;
        in_flight.clear();
        break;
      default:
        break;
    }
  };
  const auto hello_deadline = Clock::now() + std::chrono::seconds(10);
  while (!connected && Clock::now() < hello_deadline) {
    if (auto e = link.next_event(std::chrono::milliseconds(20))) handle(*e);
  }
  if (!connected) {
    ++connect_failures;  // no HELLO_ACK in time
  } else {
    const auto period =
        std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(1.0 / s.o.fps));
    // Robots are not synchronised in the field: robot i starts i/K of a period late (open loop
    // only; --sync starts them all at once, the worst case for latency).
    auto next = s.start;
    if (!s.o.closed_loop && !s.o.sync) {
      next += std::chrono::duration_cast<Clock::duration>(period * index / s.o.robots);
    }
    while (!s.o.closed_loop && next < Clock::now()) next += period;  // slots before the HELLO_ACK
    while (!lost && Clock::now() < s.stop_at) {
      const auto now = Clock::now();
      const bool due = s.o.closed_loop ? in_flight.empty() : now >= next;
      if (due) {
        if (const auto id = link.send(s.frame)) {
          in_flight[*id] = now;
          ++sent;
        }
        if (!s.o.closed_loop) next += period;
        continue;
      }
      const auto wait = s.o.closed_loop
                            ? std::chrono::milliseconds(50)
                            : std::max(std::chrono::milliseconds(0),
                                       std::chrono::duration_cast<std::chrono::milliseconds>(
                                           std::min(next, s.stop_at) - now));
      if (auto e = link.next_event(wait)) handle(*e);
    }
    // The answers still owed, then BYE (the server finishes what it has and closes).
    const auto give_up = Clock::now() + std::chrono::seconds(20);
    while (!lost && !in_flight.empty() && Clock::now() < give_up) {
      if (auto e = link.next_event(std::chrono::milliseconds(50))) handle(*e);
    }
  }
  link.close(std::chrono::milliseconds(1000));
  const std::lock_guard lock(s.stats.mutex);
  s.stats.latency_ms.insert(s.stats.latency_ms.end(), latency_ms.begin(), latency_ms.end());
  s.stats.sent += sent;
  s.stats.answered += answered;
  s.stats.errors += errors;
  s.stats.connect_failures += connect_failures;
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
  app.add_option("--label", o.label);
  CLI11_PARSE(app, argc, argv);

  Shared s;
  s.o = o;
  for (std::size_t a = 0, b; a <= o.devices_csv.size(); a = b + 1) {
    b = o.devices_csv.find(',', a);
    if (b == std::string::npos) b = o.devices_csv.size();
    if (b > a) s.devices.push_back(o.devices_csv.substr(a, b - a));
  }
  // The robot's side of the model: the edge firmware's loader, and the latent shape of this image
  // size as its encoder would plan it (no encoder, arena or packed weights needed).
  const auto loaded = edgegrasp::int8::model::load_model_file(o.egm);
  if (!loaded) {
    fmt::print(stderr, "model {} refused: {}\n", o.egm, loaded.error().describe());
    return 2;
  }
  const auto& model = *loaded;
  const auto latent_shape = edgegrasp::int8::model::plan_latent_shape(model, o.height, o.width);
  if (!latent_shape) {
    fmt::print(stderr, "cannot plan the latent for {}x{}: {}\n", o.height, o.width,
               latent_shape.error().describe());
    return 2;
  }
  std::ifstream lf(o.latent, std::ios::binary);
  const std::vector<std::uint8_t> latent{std::istreambuf_iterator<char>(lf),
                                         std::istreambuf_iterator<char>()};
  s.frame = efw::codec::latent_frame(model, *latent_shape, o.height, o.width, latent);
  efw::codec::announce_latent(model, s.hello_template);

  s.start = Clock::now();
  s.stop_at = s.start +
              std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(o.seconds));
  const auto t0 = s.start;
  std::vector<std::thread> threads;
  threads.reserve(static_cast<std::size_t>(o.robots));
  for (int r = 0; r < o.robots; ++r) threads.emplace_back([&s, r] { robot(s, r); });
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
