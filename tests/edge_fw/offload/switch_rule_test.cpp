#include "edgegrasp/edge_fw/offload/switch_rule.hpp"

#include <gtest/gtest.h>

#include <array>

#include "link_sim.hpp"

namespace edgegrasp::edge_fw::offload {
namespace {

using test::at;

constexpr std::array<bool, 3> kAll{true, true, true};

// Starts a rule on option 0 (predicted 100 ms, the others worse) at t = 0.
SwitchRule started(const SwitchConfig& config = {}) {
  SwitchRule rule(config);
  const std::array<double, 3> p{0.100, 0.200, 0.300};
  EXPECT_EQ(rule.step(at(0), p, kAll, 0).reason, Reason::kInitial);
  return rule;
}

TEST(SwitchRule, FirstStep_PicksTheBestEligible) {
  SwitchRule rule;
  const std::array<double, 3> p{0.300, 0.100, 0.050};
  const std::array<bool, 3> eligible{true, true, false};
  const SwitchResult r = rule.step(at(0), p, eligible, 0);
  EXPECT_EQ(r.option, 1u);
  EXPECT_EQ(r.reason, Reason::kInitial);
  EXPECT_EQ(rule.current(), 1u);
}

// Given option 0 held for 10 s at 100 ms, when option 1 is predicted 5 % better, then it holds.
TEST(SwitchRule, FivePercentGain_Holds) {
  SwitchRule rule = started();
  const std::array<double, 3> p{0.100, 0.095, 0.300};
  const SwitchResult r = rule.step(at(10), p, kAll, 0);
  EXPECT_EQ(r.option, 0u);
  EXPECT_EQ(r.reason, Reason::kHold);
}

TEST(SwitchRule, ThirtyPercentGain_Switches) {
  SwitchRule rule = started();
  const std::array<double, 3> p{0.100, 0.070, 0.300};
  const SwitchResult r = rule.step(at(10), p, kAll, 0);
  EXPECT_EQ(r.option, 1u);
  EXPECT_EQ(r.reason, Reason::kSwitchBetter);
  EXPECT_EQ(rule.held_since(), at(10));
}

// Given the margin is a strict "more than 10 %", then exactly 10 % holds, 11 % switches.
TEST(SwitchRule, MarginBoundary_IsStrict) {
  SwitchRule a = started();
  EXPECT_EQ(a.step(at(10), std::array<double, 3>{0.100, 0.0900001, 0.3}, kAll, 0).reason,
            Reason::kHold);
  SwitchRule b = started();
  EXPECT_EQ(b.step(at(10), std::array<double, 3>{0.100, 0.089, 0.3}, kAll, 0).reason,
            Reason::kSwitchBetter);
}

// Given a 30 % better alternative from t = 0.1 s and a 500 ms dwell, then the rule holds until
// t = 0.5 s and switches at the first step after it.
TEST(SwitchRule, BetterAlternative_WaitsForTheDwell) {
  SwitchRule rule = started();
  const std::array<double, 3> p{0.100, 0.070, 0.300};
  for (double t = 0.1; t < 0.5; t += 0.05) {
    EXPECT_EQ(rule.step(at(t), p, kAll, 0).reason, Reason::kHold) << "t = " << t;
  }
  EXPECT_EQ(rule.step(at(0.5), p, kAll, 0).reason, Reason::kSwitchBetter);
}

// Given a switch just happened, then switching back needs a full dwell again.
TEST(SwitchRule, Switch_RestartsTheDwell) {
  SwitchRule rule = started();
  ASSERT_EQ(rule.step(at(1.0), std::array<double, 3>{0.100, 0.070, 0.3}, kAll, 0).option, 1u);
  const std::array<double, 3> back{0.050, 0.070, 0.3};
  EXPECT_EQ(rule.step(at(1.2), back, kAll, 0).option, 1u);
  EXPECT_EQ(rule.step(at(1.5), back, kAll, 0).option, 0u);
}

// Given the dwell has not elapsed, when the current option becomes ineligible, then the rule
// switches at once to the best eligible.
TEST(SwitchRule, CurrentIneligible_SwitchesImmediately) {
  SwitchRule rule = started();
  const std::array<double, 3> p{0.100, 0.200, 0.300};
  const std::array<bool, 3> eligible{false, true, true};
  const SwitchResult r = rule.step(at(0.01), p, eligible, 0);
  EXPECT_EQ(r.option, 1u);
  EXPECT_EQ(r.reason, Reason::kSwitchIneligible);
}

// Given the dwell has not elapsed, when the current prediction exceeds 2x the best (a collapsed
// link), then the rule switches at once.
TEST(SwitchRule, ExplodedPrediction_SwitchesWithinTheDwell) {
  SwitchRule rule = started();
  const std::array<double, 3> p{1.900, 0.200, 0.300};
  const SwitchResult r = rule.step(at(0.01), p, kAll, 0);
  EXPECT_EQ(r.option, 1u);
  EXPECT_EQ(r.reason, Reason::kSwitchExploded);
  EXPECT_EQ(rule.step(at(0.02), std::array<double, 3>{0.150, 0.190, 0.3}, kAll, 0).reason,
            Reason::kHold);  // 1.9x is no explosion: the dwell applies again
}

TEST(SwitchRule, NothingEligible_UsesTheFallback) {
  SwitchRule rule = started();
  const std::array<bool, 3> none{false, false, false};
  const SwitchResult r = rule.step(at(0.01), std::array<double, 3>{0.1, 0.2, 0.3}, none, 2);
  EXPECT_EQ(r.option, 2u);
  EXPECT_EQ(r.reason, Reason::kFallback);
  // Once an option is eligible again, the fallback (now ineligible) is left at once.
  const SwitchResult back = rule.step(at(0.02), std::array<double, 3>{0.1, 0.2, 0.3},
                                      std::array<bool, 3>{true, false, false}, 2);
  EXPECT_EQ(back.option, 0u);
  EXPECT_EQ(back.reason, Reason::kSwitchIneligible);
}

}  // namespace
}  // namespace edgegrasp::edge_fw::offload
