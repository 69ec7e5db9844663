#include "edgegrasp/edge_fw/offload/probe_scheduler.hpp"

#include <gtest/gtest.h>

#include <array>
#include <vector>

#include "link_sim.hpp"

namespace edgegrasp::edge_fw::offload {
namespace {

using test::at;

struct Probe {
  double t;
  std::size_t option;
};

// Runs `seconds` of frames at `fps` with option 0 current; returns the probes.
std::vector<Probe> run(ProbeScheduler& s, std::span<const double> predicted,
                       std::span<const bool> eligible, double seconds, double fps = 30) {
  std::vector<Probe> probes;
  for (int i = 0; i < static_cast<int>(seconds * fps); ++i) {
    const double t = i / fps;
    const auto p = s.pick(at(t), 0, predicted, eligible);
    s.record(at(t), p.value_or(0), p.has_value());
    if (p) probes.push_back({t, *p});
  }
  return probes;
}

// Given three non-current candidates and a 1 s period at 30 frames/s for 10 s, then each is
// probed once per period (10 ± 1 times), consecutive probes of one option are at least a period
// apart, and probes of different options are spread (≥ period/3 − one frame apart).
TEST(ProbeScheduler, EachNonCurrentOption_ProbedOncePerPeriodStaggered) {
  ProbeScheduler s;
  const std::array<double, 4> p{0.1, 0.12, 0.15, 0.2};
  const std::array<bool, 4> e{true, true, true, true};
  const auto probes = run(s, p, e, 10);
  std::array<int, 4> count{};
  std::array<double, 4> last{-1e9, -1e9, -1e9, -1e9};
  for (std::size_t i = 0; i < probes.size(); ++i) {
    const Probe& pr = probes[i];
    ASSERT_NE(pr.option, 0u);
    ++count[pr.option];
    EXPECT_GE(pr.t - last[pr.option], 1.0 - 1e-9) << "option " << pr.option << " at " << pr.t;
    last[pr.option] = pr.t;
    if (i > 0) {
      EXPECT_GE(pr.t - probes[i - 1].t, 1.0 / 3 - 1.0 / 30 - 1e-9);
    }
  }
  for (std::size_t o = 1; o < 4; ++o) {
    EXPECT_GE(count[o], 9) << o;
    EXPECT_LE(count[o], 11) << o;
  }
}

// Given options never used, then the first probes take them in index order; afterwards the least
// recently used goes first.
TEST(ProbeScheduler, LeastRecentlyUsed_GoesFirst) {
  ProbeScheduler s;
  const std::array<double, 3> p{0.1, 0.1, 0.1};
  const std::array<bool, 3> e{true, true, true};
  s.record(at(0), 2, false);  // option 2 was just used (say, it was current until now)
  EXPECT_EQ(s.pick(at(0.01), 0, p, e), 1u);
  s.record(at(0.01), 1, true);
  EXPECT_EQ(s.pick(at(1.0), 0, p, e), 2u);  // used at 0 < 0.01
}

TEST(ProbeScheduler, FarSlowerOrIneligibleOption_IsNotProbed) {
  ProbeScheduler s;
  const std::array<double, 3> p{0.1, 0.5, 0.2};  // option 1 is 5x the current: over max_ratio 4
  const std::array<bool, 3> e{true, true, false};
  EXPECT_TRUE(run(s, p, e, 5).empty());
}

// Given a confirmation request for option 2, then the very next pick is option 2, even though it
// was probed a moment ago, and afterwards the normal schedule resumes.
TEST(ProbeScheduler, ConfirmRequest_IsServedOnTheNextFrame) {
  ProbeScheduler s;
  const std::array<double, 3> p{0.1, 0.1, 0.1};
  const std::array<bool, 3> e{true, true, true};
  s.record(at(0), 2, true);
  s.request_confirm(2);
  EXPECT_EQ(s.pick(at(0.03), 0, p, e), 2u);
  s.record(at(0.03), 2, true);
  EXPECT_EQ(s.pick(at(0.06), 0, p, e), std::nullopt);  // spacing: 0.5 s after the last probe
}

// Given a due candidate, when the link is not quiet (an estimator holds a possible change), then
// no scheduled probe starts, but a confirmation request still is served.
TEST(ProbeScheduler, LinkNotQuiet_OnlyConfirmationsRun) {
  ProbeScheduler s;
  const std::array<double, 3> p{0.1, 0.1, 0.1};
  const std::array<bool, 3> e{true, true, true};
  EXPECT_EQ(s.pick(at(0), 0, p, e, false), std::nullopt);
  EXPECT_EQ(s.pick(at(0), 0, p, e, true), 1u);
  s.request_confirm(2);
  EXPECT_EQ(s.pick(at(0), 0, p, e, false), 2u);
}

// Given min_frames_between = 4, then at least 4 frames separate two probes.
TEST(ProbeScheduler, MinFramesBetween_CapsTheProbeShare) {
  ProbeConfig c;
  c.min_frames_between = 4;
  ProbeScheduler s(c);
  const std::array<double, 6> p{0.1, 0.1, 0.1, 0.1, 0.1, 0.1};
  const std::array<bool, 6> e{true, true, true, true, true, true};
  const auto probes = run(s, p, e, 10, 10);  // 10 frames/s: five candidates would want 5/s
  for (std::size_t i = 1; i < probes.size(); ++i) {
    EXPECT_GE(probes[i].t - probes[i - 1].t, 0.5 - 1e-9);
  }
  EXPECT_GE(probes.size(), 19u);
}

TEST(ProbeScheduler, ZeroPeriod_DisablesProbes) {
  ProbeConfig c;
  c.period = Duration::zero();
  ProbeScheduler s(c);
  const std::array<double, 3> p{0.1, 0.1, 0.1};
  const std::array<bool, 3> e{true, true, true};
  EXPECT_TRUE(run(s, p, e, 5).empty());
}

}  // namespace
}  // namespace edgegrasp::edge_fw::offload
