// The selector's target (edge_fw/offload/README.md): after the uplink rate changes mid-run, AUTO
// follows within 2 s, without flapping, at the frame rates the pipeline reaches (10–30 frames/s),
// in a deterministic simulation of the link (link_sim.hpp).
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <string>
#include <tuple>

#include "link_sim.hpp"

namespace edgegrasp::edge_fw::offload {
namespace {

using test::kMbit;

// EDGEGRASP_OFFLOAD_SEEDS / EDGEGRASP_OFFLOAD_JITTER widen the sweep by hand (README figures);
// ctest runs the defaults.
double env_or(const char* name, double fallback) {
  const char* v = std::getenv(name);
  return v ? std::atof(v) : fallback;
}

std::size_t index_of(const std::vector<test::SimOption>& options, const std::string& name) {
  for (std::size_t i = 0; i < options.size(); ++i) {
    if (options[i].spec.name == name) return i;
  }
  ADD_FAILURE() << "no option " << name;
  return 0;
}

struct RateChange {
  const char* label;
  double before_mbit;
  double after_mbit;
  const char* best_before;
  const char* best_after;
  bool l2_and_local_only;  ///< a board with one codec point and the local detector
};

void PrintTo(const RateChange& c, std::ostream* os) {
  *os << c.label;
}

class RateChangeTest : public ::testing::TestWithParam<std::tuple<RateChange, double>> {};

// Given the seven offload options on a link at rate A for 8 s, when the rate becomes B, then within
// 2 s the current option is the one best at B and stays so to the end (6 s later), and the current
// option did not change in the 5 s before the change (settled, no flapping).
TEST_P(RateChangeTest, RateChanges_FollowsWithinTwoSecondsWithoutFlapping) {
  const RateChange& c = std::get<0>(GetParam());
  const double fps = std::get<1>(GetParam());
  std::vector<test::SimOption> options = test::offload_options();
  if (c.l2_and_local_only) {
    options = {options[index_of(options, "latent2")], options[index_of(options, "local")]};
  }
  const std::vector<OptionSpec> specs = test::specs(options);
  const std::size_t before = index_of(options, c.best_before);
  const std::size_t after = index_of(options, c.best_after);
  constexpr double kChange = 8.0;
  const test::Link link{c.before_mbit * kMbit, c.after_mbit * kMbit, kChange};

  // Three jitter sequences: the result must not hinge on one lucky run.
  const auto seeds = static_cast<std::uint64_t>(env_or("EDGEGRASP_OFFLOAD_SEEDS", 3));
  double worst = 0;
  double probe_share = 0;
  for (std::uint64_t seed = 1; seed <= seeds; ++seed) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    std::string error;
    auto selector = Selector::create({}, specs, test::kOriginalAccuracy, &error);
    ASSERT_TRUE(selector) << error;
    test::SimConfig config;
    config.duration_s = kChange + 6.0;
    config.fps = fps;
    config.seed = seed;
    config.jitter = env_or("EDGEGRASP_OFFLOAD_JITTER", config.jitter);
    const auto frames = test::simulate(*selector, options, link, config);

    const auto change =
        std::find_if(frames.begin(), frames.end(), [&](const auto& f) { return f.t >= kChange; });
    const double settled_before =
        test::settled_on(std::vector<test::SimFrame>(frames.begin(), change), before);
    EXPECT_LE(settled_before, kChange - 5.0) << "not settled on " << c.best_before << " before";
    EXPECT_EQ(test::switches(frames, kChange - 5.0, kChange), 0);

    const double settled_after = test::settled_on(frames, after);
    EXPECT_LE(settled_after - kChange, 2.0)
        << "on " << c.best_after << " only from t = " << settled_after;
    // At most the one switch (or two via an intermediate option) after the change.
    EXPECT_LE(test::switches(frames, kChange, config.duration_s), 2);

    int probes = 0;
    for (const auto& f : frames) probes += f.probe ? 1 : 0;
    worst = std::max(worst, settled_after - kChange);
    probe_share += probes / static_cast<double>(frames.size()) / static_cast<double>(seeds);
  }
  std::printf("%s at %.0f fps: on %s at most %.3f s after the change; %.1f %% of frames probes\n",
              c.label, fps, c.best_after, worst, 100 * probe_share);
}

// Expected bests from the latency of each option, 10 ms RTT (ms, R in bytes/ms): RAW 31 + 230400/R,
// JPEG 38 + 15000/R, latent0 75 + 5400/R, latent2 72 + 1200/R, LOCAL 400. 1000 → 1 Mbit/s is the
// hardest case: a RAW frame handed over just after the change needs 1.84 s at 1 Mbit/s, and no
// decision can happen before it ends (one frame in flight); with a pipelined app,
// on_write_pending would show the collapse sooner.
INSTANTIATE_TEST_SUITE_P(
    Rates, RateChangeTest,
    ::testing::Combine(
        ::testing::Values(RateChange{"1_to_50Mbit", 1, 50, "latent2", "jpeg90", false},
                          RateChange{"50_to_1Mbit", 50, 1, "jpeg90", "latent2", false},
                          RateChange{"50_to_1000Mbit", 50, 1000, "jpeg90", "raw", false},
                          RateChange{"1000_to_50Mbit", 1000, 50, "raw", "jpeg90", false},
                          RateChange{"1000_to_1Mbit", 1000, 1, "raw", "latent2", false},
                          RateChange{"1_to_0.02Mbit_local", 1, 0.02, "latent2", "local", true},
                          RateChange{"0.02_to_1Mbit_local", 0.02, 1, "local", "latent2", true}),
        ::testing::Values(10.0, 30.0)),
    [](const ::testing::TestParamInfo<std::tuple<RateChange, double>>& param) {
      std::string name = std::get<0>(param.param).label;
      for (char& ch : name) {
        if (ch == '.') ch = '_';
      }
      return name + "_at" + std::to_string(static_cast<int>(std::get<1>(param.param))) + "fps";
    });

// Given a link at 3.25 Mbit/s, where JPEG and latent2 are predicted within a few percent of each
// other (38 + 15000/R ≈ 72 + 1200/R ms), when 20 s of jittered frames run, then the current
// option changes at most once after the first 3 s.
TEST(RateChange, NearEqualOptions_DoNotFlap) {
  const auto options = test::offload_options();
  const auto specs = test::specs(options);
  auto selector = Selector::create({}, specs, test::kOriginalAccuracy);
  ASSERT_TRUE(selector);
  test::SimConfig config;
  config.duration_s = 20;
  const auto frames =
      test::simulate(*selector, options, test::Link{3.25 * kMbit, 3.25 * kMbit}, config);
  EXPECT_LE(test::switches(frames, 3.0, config.duration_s), 1);
}

// Given the same near-equal point reached by a change from 50 Mbit/s, then the selector moves at
// most twice after the change and not at all in its last 4 s.
TEST(RateChange, ChangeToNearEqualRate_SettlesWithoutFlapping) {
  const auto options = test::offload_options();
  const auto specs = test::specs(options);
  auto selector = Selector::create({}, specs, test::kOriginalAccuracy);
  ASSERT_TRUE(selector);
  test::SimConfig config;
  config.duration_s = 16;
  const auto frames =
      test::simulate(*selector, options, test::Link{50 * kMbit, 3.25 * kMbit, 8.0}, config);
  EXPECT_LE(test::switches(frames, 8.0, 16.0), 2);
  EXPECT_EQ(test::switches(frames, 12.0, 16.0), 0);
}

}  // namespace
}  // namespace edgegrasp::edge_fw::offload
