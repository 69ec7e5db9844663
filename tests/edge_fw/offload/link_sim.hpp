#pragma once
// A deterministic simulation of the robot's pipeline over an uplink whose rate changes, for the
// selector's end-to-end tests. One frame in flight at a time: capture → edge compute → write
// (bytes over the link at the simulated rate, integrated piecewise across a rate change) → the
// answer arrives one RTT plus the server's compute later. The next capture waits for the camera
// (1/fps) and for the pipeline (the write's end, or the local detection's). Write completions,
// results and PONGs reach the selector at their own simulated times, in time order, before the
// next decision. Jitter comes from a fixed-seed generator, so every run is identical.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "edgegrasp/edge_fw/offload/selector.hpp"

namespace edgegrasp::edge_fw::offload::test {

inline TimePoint at(double s) {
  return TimePoint{} + std::chrono::seconds(1000) +
         std::chrono::duration_cast<Duration>(std::chrono::duration<double>(s));
}
inline Duration dur(double s) {
  return std::chrono::duration_cast<Duration>(std::chrono::duration<double>(s));
}
inline constexpr double kMbit = 125'000.0;  // bytes per second in 1 Mbit/s

/// What an option really costs in the simulation (the selector only sees OptionSpec priors).
struct SimOption {
  OptionSpec spec;
  double bytes = 0;
  double edge_s = 0;
  double server_s = 0;
};

/// The seven options the selector chooses from: RAW, JPEG, four LATENT points, LOCAL; accuracies
/// from the model cards (models/codec/MODEL_CARD.md, synth_test_single: original 94 %, points
/// 96/91/93/79 %).
inline std::vector<SimOption> offload_options() {
  auto make = [](const char* name, Scheme scheme, double accuracy, double bytes, double edge_ms,
                 double server_ms) {
    SimOption o;
    o.spec.name = name;
    o.spec.scheme = scheme;
    o.spec.accuracy = accuracy;
    o.spec.nominal_bytes = bytes;
    o.spec.nominal_edge_compute = dur(edge_ms * 1e-3);
    o.spec.nominal_server_compute = dur(server_ms * 1e-3);
    o.bytes = bytes;
    o.edge_s = edge_ms * 1e-3;
    o.server_s = server_ms * 1e-3;
    return o;
  };
  return {make("raw", Scheme::kRaw, 0.94, 230400, 1, 20),
          make("jpeg90", Scheme::kJpeg, 0.94, 15000, 6, 22),
          make("latent0", Scheme::kLatent, 0.96, 5400, 40, 25),
          make("latent1", Scheme::kLatent, 0.91, 2600, 38, 25),
          make("latent2", Scheme::kLatent, 0.93, 1200, 37, 25),
          make("latent3", Scheme::kLatent, 0.79, 380, 36, 25),
          make("local", Scheme::kLocal, 0.94, 0, 400, 0)};
}
inline constexpr double kOriginalAccuracy = 0.94;

inline std::vector<OptionSpec> specs(const std::vector<SimOption>& options) {
  std::vector<OptionSpec> out;
  for (const SimOption& o : options) out.push_back(o.spec);
  return out;
}

/// Piecewise-constant rate: `before` until change_at_s, then `after` (bytes/s).
struct Link {
  double before = kMbit;
  double after = kMbit;
  double change_at_s = 1e9;

  double rate(double t) const { return t < change_at_s ? before : after; }
  /// When `bytes` handed over at `start` have all crossed the link.
  double finish(double start, double bytes) const {
    if (start < change_at_s) {
      const double end = start + bytes / before;
      if (end <= change_at_s) return end;
      bytes -= (change_at_s - start) * before;
      start = change_at_s;
    }
    return start + bytes / after;
  }
};

struct SimFrame {
  double t = 0;
  std::size_t option = 0;
  std::size_t current = 0;
  Reason reason = Reason::kInitial;
  bool probe = false;
  double latency_s = 0;
};

struct SimConfig {
  double fps = 30;
  double rtt_s = 0.010;
  double pong_period_s = 0.5;
  double duration_s = 14;
  double jitter = 0.05;  ///< ± fraction on compute times and sizes (RTT: twice that)
  std::uint64_t seed = 1;
};

class Jitter {
 public:
  explicit Jitter(std::uint64_t seed) : state_(seed * 0x9E3779B97F4A7C15ULL + 1) {}
  /// 1 ± amplitude, uniform.
  double factor(double amplitude) {
    state_ = state_ * 6364136223846793005ULL + 1442695040888963407ULL;
    const double u = static_cast<double>(state_ >> 11) * 0x1.0p-53;  // [0, 1)
    return 1.0 + amplitude * (2.0 * u - 1.0);
  }

 private:
  std::uint64_t state_;
};

inline std::vector<SimFrame> simulate(Selector& selector, const std::vector<SimOption>& options,
                                      const Link& link, const SimConfig& config) {
  struct Event {
    double t;
    int kind;  // 0 write done, 1 result, 2 pong
    std::size_t option;
    WriteSample write;
    Decision decision;
    FrameResult result;
  };
  std::vector<Event> pending;
  std::vector<SimFrame> frames;
  Jitter jitter(config.seed);
  double next_pong = 0;
  auto deliver_until = [&](double t) {
    while (next_pong <= t) {
      pending.push_back(Event{next_pong, 2, 0, {}, {}, {}});
      next_pong += config.pong_period_s;
    }
    std::stable_sort(pending.begin(), pending.end(),
                     [](const Event& a, const Event& b) { return a.t < b.t; });
    std::size_t done = 0;
    for (; done < pending.size() && pending[done].t <= t; ++done) {
      const Event& e = pending[done];
      if (e.kind == 0) selector.on_write_complete(at(e.t), e.option, e.write);
      if (e.kind == 1) selector.on_frame_result(at(e.t), e.decision, e.result);
      if (e.kind == 2)
        selector.on_rtt(at(e.t), dur(config.rtt_s * jitter.factor(2 * config.jitter)));
    }
    pending.erase(pending.begin(), pending.begin() + static_cast<std::ptrdiff_t>(done));
  };

  double t = 0;
  while (t < config.duration_s) {
    deliver_until(t);
    const Decision d = selector.decide(at(t));
    const SimOption& o = options[d.option];
    const double edge = o.edge_s * jitter.factor(config.jitter);
    FrameResult result;
    result.edge_compute = dur(edge);
    double pipeline_free = t + edge;
    double done = t + edge;
    if (uses_network(o.spec.scheme)) {
      const double bytes = std::round(o.bytes * jitter.factor(config.jitter));
      const double start = t + edge;
      const double end = link.finish(start, bytes);
      const double server = o.server_s * jitter.factor(config.jitter);
      const double rtt = config.rtt_s * jitter.factor(2 * config.jitter);
      WriteSample write;
      write.bytes = static_cast<std::size_t>(bytes);
      write.elapsed = dur(end - start);
      pending.push_back(Event{end, 0, d.option, write, {}, {}});
      result.bytes_sent = write.bytes;
      result.server_compute = dur(server);
      done = end + rtt + server;
      pipeline_free = end;
    }
    result.latency = dur(done - t);
    pending.push_back(Event{done, 1, d.option, {}, d, result});
    frames.push_back(SimFrame{t, d.option, d.current, d.reason, d.probe, done - t});
    t = std::max(t + 1.0 / config.fps, pipeline_free);
  }
  return frames;
}

/// Number of changes of the current option among frames with t in [from, to).
inline int switches(const std::vector<SimFrame>& frames, double from, double to) {
  int n = 0;
  for (std::size_t i = 1; i < frames.size(); ++i) {
    if (frames[i].t >= from && frames[i].t < to && frames[i].current != frames[i - 1].current) ++n;
  }
  return n;
}

/// The earliest time from which the current option is `option` for every later frame (or +inf).
inline double settled_on(const std::vector<SimFrame>& frames, std::size_t option) {
  double since = 1e18;
  for (const SimFrame& f : frames) {
    if (f.current != option) {
      since = 1e18;
    } else if (since > 1e17) {
      since = f.t;
    }
  }
  return since;
}

}  // namespace edgegrasp::edge_fw::offload::test
