#include "edgegrasp/edge_fw/offload/selector.hpp"

#include <gtest/gtest.h>

#include <map>
#include <string>

#include "link_sim.hpp"

namespace edgegrasp::edge_fw::offload {
namespace {

using test::at;
using test::dur;

constexpr std::size_t kRaw = 0, kJpeg = 1, kLatent0 = 2, kLatent1 = 3, kLatent2 = 4, kLatent3 = 5,
                      kLocal = 6;

Selector make(const std::vector<OptionSpec>& specs, double original = test::kOriginalAccuracy,
              const SelectorConfig& config = {}) {
  std::string error;
  auto s = Selector::create(config, specs, original, &error);
  EXPECT_TRUE(s) << error;
  return std::move(*s);
}

TEST(Selector, Create_RejectsInvalidOptions) {
  const auto good = test::specs(test::offload_options());
  std::string error;
  EXPECT_FALSE(Selector::create({}, {}, 0.9, &error));
  EXPECT_NE(error.find("option count"), std::string::npos);
  EXPECT_FALSE(Selector::create({}, good, 1.5, &error));
  auto bad = good;
  bad[1].name = bad[0].name;
  EXPECT_FALSE(Selector::create({}, bad, 0.9, &error));
  EXPECT_NE(error.find("duplicate"), std::string::npos);
  bad = good;
  bad[0].name = std::string(kMaxNameBytes + 1, 'x');
  EXPECT_FALSE(Selector::create({}, bad, 0.9, &error));
  bad = good;
  bad[0].accuracy = NAN;
  EXPECT_FALSE(Selector::create({}, bad, 0.9, &error));
  bad = good;
  bad[kLocal].nominal_bytes = 10;
  EXPECT_FALSE(Selector::create({}, bad, 0.9, &error));
  EXPECT_NE(error.find("LOCAL"), std::string::npos);
  bad = good;
  bad[0].nominal_edge_compute = -std::chrono::milliseconds(1);
  EXPECT_FALSE(Selector::create({}, bad, 0.9, &error));
  std::vector<OptionSpec> many(kMaxOptions + 1, good[kJpeg]);
  for (std::size_t i = 0; i < many.size(); ++i) many[i].name = "jpeg" + std::to_string(i);
  EXPECT_FALSE(Selector::create({}, many, 0.9, &error));
  EXPECT_TRUE(Selector::create({}, good, 0.94, &error)) << error;
}

// Given nothing measured yet (1 Mbit/s and 20 ms priors, θ = prior), then the first decision is
// latent2 with reason initial, and reports the priors and each option's prediction
// (bytes/rate + rtt + edge + server; LOCAL: its compute only).
TEST(Selector, FirstDecision_IsTheBestEligibleAndReportsItsInputs) {
  Selector s = make(test::specs(test::offload_options()));
  const Decision d = s.decide(at(0));
  EXPECT_EQ(d.seq, 1u);
  EXPECT_EQ(d.option, kLatent2);
  EXPECT_EQ(d.current, kLatent2);
  EXPECT_EQ(d.reason, Reason::kInitial);
  EXPECT_FALSE(d.probe);
  EXPECT_EQ(d.throughput_bytes_per_s, 125000);
  EXPECT_EQ(d.throughput_source, ThroughputSource::kPrior);
  EXPECT_DOUBLE_EQ(d.rtt_s, 0.020);
  EXPECT_FALSE(d.model_fitted);
  ASSERT_EQ(d.option_count, 7u);
  EXPECT_EQ(d.options[kLatent2].name, "latent2");
  EXPECT_NEAR(d.options[kLatent2].predicted_s, 0.0096 + 0.020 + 0.037 + 0.025, 1e-12);
  EXPECT_NEAR(d.options[kRaw].predicted_s, 1.8432 + 0.020 + 0.001 + 0.020, 1e-12);
  EXPECT_NEAR(d.options[kLocal].predicted_s, 0.400, 1e-12);
  EXPECT_EQ(d.options[kLocal].bytes, 0);
  EXPECT_EQ(d.options[kLocal].server_compute_s, 0);
  EXPECT_FALSE(d.options[kLatent1].eligible);  // 0.91 < 0.94 − 0.02
  EXPECT_FALSE(d.options[kLatent3].eligible);  // 0.79
  EXPECT_TRUE(d.options[kLatent0].eligible);
}

// Given a 10 s run at 1 Mbit/s, then the fastest option (latent3, 79 % accurate) and latent1
// (91 %) are never used, not even as probes: the accuracy constraint excludes them.
TEST(Selector, AccuracyConstraint_NeverUsesAnOptionBelowTheMargin) {
  const auto options = test::offload_options();
  Selector s = make(test::specs(options));
  test::SimConfig c;
  c.duration_s = 10;
  const auto frames = test::simulate(s, options, test::Link{}, c);
  for (const auto& f : frames) {
    EXPECT_NE(f.option, kLatent3) << f.t;
    EXPECT_NE(f.option, kLatent1) << f.t;
  }
}

// Given a margin of 0.2 instead, then latent3 (380 B) is eligible and, at 1 Mbit/s, chosen.
TEST(Selector, WiderAccuracyMargin_AdmitsTheSmallestPoint) {
  const auto options = test::offload_options();
  SelectorConfig config;
  config.accuracy_margin = 0.2;
  Selector s = make(test::specs(options), test::kOriginalAccuracy, config);
  EXPECT_EQ(s.decide(at(0)).option, kLatent3);
}

// Given an original accuracy of 0.99 no option comes within 0.02 of, then the selector falls
// back to the most accurate option (latent0, 96 %) and every decision says so.
TEST(Selector, NothingEligible_FallsBackToTheMostAccurateAndSaysSo) {
  Selector s = make(test::specs(test::offload_options()), 0.99);
  for (int i = 0; i < 60; ++i) {
    const Decision d = s.decide(at(i / 30.0));
    EXPECT_EQ(d.option, kLatent0);
    EXPECT_EQ(d.reason, Reason::kFallback);
    EXPECT_FALSE(d.probe);
  }
}

OptionSpec latent(const char* name, double bytes, double edge_ms) {
  OptionSpec o;
  o.name = name;
  o.scheme = Scheme::kLatent;
  o.accuracy = 0.94;
  o.nominal_bytes = bytes;
  o.nominal_edge_compute = dur(edge_ms * 1e-3);
  o.nominal_server_compute = std::chrono::milliseconds(25);
  return o;
}

// Given three options trading bytes for compute (81, 83 and 89 ms predicted at the priors, none
// dominated) and no feedback, when 10 s of frames are decided at 30 frames/s, then the current
// option never changes, each other option is probed 9–11 times (period 1 s), every probe is
// flagged and is the only kind of frame off the current option.
TEST(Selector, Probes_AtThePeriodOnEachNonCurrentOption_CurrentUnchanged) {
  const std::vector<OptionSpec> specs{latent("a", 2000, 20), latent("b", 1000, 30),
                                      latent("c", 500, 40)};
  Selector s = make(specs);
  std::map<std::size_t, int> probes;
  std::size_t current = 99;
  for (int i = 0; i < 300; ++i) {
    const Decision d = s.decide(at(i / 30.0));
    if (i == 0) current = d.current;
    EXPECT_EQ(d.current, current) << i;
    EXPECT_EQ(d.probe, d.reason == Reason::kProbe);
    EXPECT_EQ(d.probe, d.option != d.current);
    if (d.probe) ++probes[d.option];
  }
  EXPECT_EQ(probes.size(), 2u);
  for (const auto& [option, n] : probes) {
    EXPECT_NE(option, current);
    EXPECT_GE(n, 9) << option;
    EXPECT_LE(n, 11) << option;
  }
}

// Given latent0 and latent2 where latent0 has more bytes and more compute, then latent0 can
// never be predicted better and is never probed.
TEST(Selector, DominatedOption_IsNeverProbed) {
  auto specs = test::specs(test::offload_options());
  specs = {specs[kLatent0], specs[kLatent2]};
  Selector s = make(specs);
  for (int i = 0; i < 150; ++i) {
    const Decision d = s.decide(at(i / 30.0));
    EXPECT_EQ(d.option, 1u) << i;
  }
}

// Given a run on latent2, when the link goes down, then the next decision is LOCAL at once
// (switch_ineligible, whatever the dwell), network options are ineligible, and no probe leaves;
// when it comes back, the selector returns to a network option at once (LOCAL's 400 ms is more
// than twice latent2's prediction).
TEST(Selector, LinkDown_SwitchesToLocalAtOnceAndBackWhenUp) {
  Selector s = make(test::specs(test::offload_options()));
  ASSERT_EQ(s.decide(at(0)).option, kLatent2);
  s.set_link_up(false);
  const Decision down = s.decide(at(0.03));
  EXPECT_EQ(down.option, kLocal);
  EXPECT_EQ(down.reason, Reason::kSwitchIneligible);
  EXPECT_FALSE(down.link_up);
  EXPECT_FALSE(down.options[kLatent2].eligible);
  for (int i = 2; i < 60; ++i) EXPECT_EQ(s.decide(at(i / 30.0)).option, kLocal);
  s.set_link_up(true);
  const Decision up = s.decide(at(2.01));
  EXPECT_EQ(up.option, kLatent2);
  EXPECT_EQ(up.reason, Reason::kSwitchExploded);
}

// Given a board without the local detector, when the link goes down, then nothing is available:
// the decision falls back to the most accurate option and says so.
TEST(Selector, LinkDownWithoutLocal_FallsBack) {
  auto specs = test::specs(test::offload_options());
  specs.pop_back();
  Selector s = make(specs);
  s.decide(at(0));
  s.set_link_up(false);
  const Decision d = s.decide(at(0.03));
  EXPECT_EQ(d.reason, Reason::kFallback);
  EXPECT_EQ(d.option, kLatent0);
}

TEST(Selector, UnavailableOption_IsLeftAtOnce) {
  Selector s = make(test::specs(test::offload_options()));
  ASSERT_EQ(s.decide(at(0)).option, kLatent2);
  s.set_available(kLatent2, false);
  const Decision d = s.decide(at(0.03));
  EXPECT_NE(d.option, kLatent2);
  EXPECT_EQ(d.reason, Reason::kSwitchIneligible);
  EXPECT_EQ(s.current(), d.option);
}

// Given latent2 current against JPEG (168 ms at the priors), when latent2's frames report a slower
// encoder, then the selector follows the hysteresis: with JPEG 5 % better it holds for 3 s; with
// JPEG 30 % better it switches (switch_better) as soon as the edge-compute estimate, moving at its
// 1 s half-life, makes the gain exceed 10 % (about 0.25 s).
TEST(Selector, EdgeComputeFeedback_HysteresisHoldsFivePercentAndSwitchesOnThirty) {
  auto specs = test::specs(test::offload_options());
  specs = {specs[kJpeg], specs[kLatent2]};  // jpeg 168 ms, latent2 91.6 ms at the priors
  SelectorConfig config;
  config.probes.period = Duration::zero();  // isolate the switching rule
  Selector s = make(specs, test::kOriginalAccuracy, config);
  ASSERT_EQ(s.decide(at(0)).option, 1u);
  // latent2 at edge e predicts 54.6 ms + e; jpeg stays 168 ms. 5 % better: e = 122.2 ms.
  auto feed = [&](double t, double edge_s) {
    const Decision d = s.decide(at(t));
    FrameResult r;
    r.bytes_sent = 1200;
    r.edge_compute = dur(edge_s);
    r.server_compute = dur(0.025);
    r.latency = dur(0.0546 + edge_s);
    s.on_frame_result(at(t + 0.001), d, r);
    return d;
  };
  for (double t = 0.03; t < 3; t += 0.03) EXPECT_EQ(feed(t, 0.1222).option, 1u) << t;
  // 30 % better: latent2 at 240 ms (edge 185.4 ms) against jpeg 168 ms.
  double switched = -1;
  for (double t = 3; t < 6 && switched < 0; t += 0.03) {
    const Decision d = feed(t, 0.1854);
    if (d.option == 0) {
      EXPECT_EQ(d.reason, Reason::kSwitchBetter);
      switched = t;
    }
  }
  EXPECT_GT(switched, 3.1);
  EXPECT_LT(switched, 3.6);
}

// Given PONGs and TCP_INFO, then the decision's RTT follows them and a delivery rate becomes the
// throughput; frame results replace the option's priors.
TEST(Selector, Measurements_ShowInTheNextDecision) {
  Selector s = make(test::specs(test::offload_options()));
  s.on_rtt(at(0), std::chrono::milliseconds(8));
  TcpInfoSample info;
  info.delivery_rate_bytes_per_s = 2e6;
  info.rtt = std::chrono::milliseconds(8);
  s.on_tcp_info(at(0.01), info);
  const Decision d = s.decide(at(0.02));
  EXPECT_NEAR(d.rtt_s, 0.008, 1e-12);
  EXPECT_EQ(d.throughput_bytes_per_s, 2e6);
  EXPECT_EQ(d.throughput_source, ThroughputSource::kDelivery);
  FrameResult r;
  r.bytes_sent = 900;
  r.edge_compute = std::chrono::milliseconds(50);
  r.server_compute = std::chrono::milliseconds(30);
  r.latency = std::chrono::milliseconds(90);
  s.on_frame_result(at(0.1), d, r);
  const Decision next = s.decide(at(0.12));
  EXPECT_EQ(next.options[d.option].bytes, 900);
  EXPECT_NEAR(next.options[d.option].edge_compute_s, 0.050, 1e-12);
  EXPECT_NEAR(next.options[d.option].server_compute_s, 0.030, 1e-12);
}

// RAW and JPEG q90 on a link whose app-limited delivery rate says 100 MB/s, RTT 1 ms, no probes.
Selector token_bucket_selector() {
  auto specs = test::specs(test::offload_options());
  specs = {specs[kRaw], specs[kJpeg]};
  SelectorConfig config;
  config.probes.period = Duration::zero();
  Selector s = make(specs, test::kOriginalAccuracy, config);
  s.on_rtt(at(0), std::chrono::milliseconds(1));
  TcpInfoSample info;
  info.delivery_rate_bytes_per_s = 100e6;
  info.app_limited = true;
  info.rtt = std::chrono::milliseconds(1);
  s.on_tcp_info(at(0.001), info);
  return s;
}

// Given a link that carries small frames at line rate and big ones at its sustained rate (a token
// bucket: the app-limited delivery rate says 100 MB/s), when a RAW frame's own transfer takes
// 180 ms, then RAW's next prediction carries those 180 ms and JPEG is chosen over it; once RAW's
// own sample is older than own_transfer_fresh_for, the shared estimate alone predicts it again.
TEST(Selector, OwnTransferTime_BigFramesOnATokenBucketArePredictedSlow) {
  Selector s = token_bucket_selector();
  const Decision first = s.decide(at(0.01));
  ASSERT_EQ(first.option, 0u) << "RAW is best while every frame looks like line rate";
  FrameResult r;
  r.bytes_sent = 230400;
  r.edge_compute = std::chrono::milliseconds(1);
  r.server_compute = std::chrono::milliseconds(20);
  r.latency = std::chrono::milliseconds(202);  // 180 ms transfer + 1 ms RTT + compute
  s.on_frame_result(at(0.21), first, r);
  const Decision next = s.decide(at(0.22));
  EXPECT_NEAR(next.options[0].transfer_s, 0.180, 0.002);
  EXPECT_NEAR(next.options[1].transfer_s, 15000 / 100e6, 1e-6);
  EXPECT_GT(next.options[0].predicted_s, next.options[1].predicted_s);
  EXPECT_EQ(next.option, 1u);
  const Decision later = s.decide(at(0.21 + 2.5));
  EXPECT_NEAR(later.options[0].transfer_s, 230400 / later.throughput_bytes_per_s, 1e-9);
}

// Given JPEG's own frames measured at 50 ms of transfer and RAW (more bytes) never measured, then
// RAW's predicted transfer is at least JPEG's: more bytes never cross faster.
TEST(Selector, OwnTransferTime_BoundsEveryOptionWithMoreBytes) {
  Selector s = token_bucket_selector();
  Decision d = s.decide(at(0.01));
  d.option = 1;  // as if JPEG had been chosen
  FrameResult r;
  r.bytes_sent = 15000;
  r.edge_compute = std::chrono::milliseconds(6);
  r.server_compute = std::chrono::milliseconds(22);
  r.latency = std::chrono::milliseconds(79);  // 50 ms transfer + 1 ms RTT + compute
  s.on_frame_result(at(0.09), d, r);
  const Decision next = s.decide(at(0.1));
  EXPECT_NEAR(next.options[1].transfer_s, 0.050, 0.002);
  EXPECT_GE(next.options[0].transfer_s, next.options[1].transfer_s);
}

// Given a result that reports only the bytes (compute times and latency left "not measured"),
// then the option's compute estimates keep their priors and the model gets no observation.
TEST(Selector, UnmeasuredResultFields_LeaveTheEstimatesAlone) {
  Selector s = make(test::specs(test::offload_options()));
  const Decision d = s.decide(at(0));
  FrameResult r;
  r.bytes_sent = 1000;
  s.on_frame_result(at(0.1), d, r);
  const Decision next = s.decide(at(0.12));
  EXPECT_EQ(next.options[d.option].bytes, 1000);
  EXPECT_NEAR(next.options[d.option].edge_compute_s, 0.037, 1e-12);
  EXPECT_NEAR(next.options[d.option].server_compute_s, 0.025, 1e-12);
  EXPECT_EQ(s.model().observations(), 0u);
}

}  // namespace
}  // namespace edgegrasp::edge_fw::offload
