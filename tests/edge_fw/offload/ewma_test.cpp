#include "edgegrasp/edge_fw/offload/ewma.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "link_sim.hpp"

namespace edgegrasp::edge_fw::offload {
namespace {

using test::at;
using test::dur;

TEST(Ewma, NoSamples_ReportsThePrior) {
  const Ewma e({}, 5.0);
  EXPECT_EQ(e.value(), 5.0);
  EXPECT_FALSE(e.has_samples());
  EXPECT_EQ(e.age(at(0)), Duration::max());
}

TEST(Ewma, FirstSample_ReplacesThePrior) {
  Ewma e({}, 5.0);
  EXPECT_EQ(e.add(at(0), 2.0), SampleFate::kApplied);
  EXPECT_EQ(e.value(), 2.0);
  EXPECT_EQ(e.count(), 1u);
}

// Given samples one half-life apart, then the old value keeps exactly half its weight.
TEST(Ewma, SampleOneHalfLifeLater_WeighsOneHalf) {
  EwmaConfig c;
  c.half_life = std::chrono::milliseconds(500);
  Ewma e(c, 0);
  e.add(at(0), 1.0);
  e.add(at(0.5), 3.0);
  EXPECT_DOUBLE_EQ(e.value(), 2.0);
}

TEST(Ewma, HalfLifeInSamples_HalvesPerThatManySamples) {
  EwmaConfig c;
  c.half_life = std::chrono::hours(1000);  // time decay negligible
  c.half_life_samples = 1;
  Ewma e(c, 0);
  e.add(at(0), 1.0);
  e.add(at(0.001), 3.0);
  EXPECT_NEAR(e.value(), 2.0, 1e-6);
}

// Given noisy samples around 2.0 (±10 %) at 30 per second, then after 3 s the estimate is within
// 3 % of 2.0 whatever the prior.
TEST(Ewma, ConstantSamples_ConvergeToTheValue) {
  Ewma e({}, 100.0);
  test::Jitter j(7);
  for (int i = 0; i < 90; ++i) e.add(at(i / 30.0), 2.0 * j.factor(0.1));
  EXPECT_NEAR(e.value(), 2.0, 0.06);
}

TEST(Ewma, LoneSpike_IsHeldAndChangesNothing) {
  Ewma e({}, 0);
  for (int i = 0; i < 10; ++i) e.add(at(i * 0.03), 1.0);
  EXPECT_EQ(e.add(at(0.30), 50.0), SampleFate::kHeld);
  EXPECT_EQ(e.value(), 1.0);
  EXPECT_EQ(e.add(at(0.33), 1.0), SampleFate::kApplied);  // refuted: the spike is forgotten
  EXPECT_EQ(e.value(), 1.0);
  EXPECT_EQ(e.add(at(0.36), 50.0), SampleFate::kHeld);  // a new run starts from scratch
}

TEST(Ewma, TwoOutliersOnOneSide_JumpToTheirMean) {
  Ewma e({}, 0);
  for (int i = 0; i < 10; ++i) e.add(at(i * 0.03), 1.0);
  EXPECT_EQ(e.add(at(0.30), 40.0), SampleFate::kHeld);
  EXPECT_EQ(e.add(at(0.33), 60.0), SampleFate::kLevelShift);
  EXPECT_EQ(e.value(), 50.0);
}

TEST(Ewma, OutliersOnBothSides_AreNoLevelShift) {
  Ewma e({}, 0);
  for (int i = 0; i < 10; ++i) e.add(at(i * 0.03), 1.0);
  EXPECT_EQ(e.add(at(0.30), 50.0), SampleFate::kHeld);
  EXPECT_EQ(e.add(at(0.33), 0.01), SampleFate::kHeld);
  EXPECT_EQ(e.value(), 1.0);
}

// Given a held outlier no sample confirms, then after half_life + 2 × its span (0.5 + 2 × 0.1 s)
// the estimator is no longer holding, and the next outlier starts a new run instead of shifting.
TEST(Ewma, UnconfirmedOutlier_ExpiresAfterHalfLifePlusTwiceItsSpan) {
  Ewma e({}, 0);
  for (int i = 0; i < 10; ++i) e.add(at(i * 0.03), 1.0);
  EXPECT_EQ(e.add(at(0.30), 50.0, dur(0.1)), SampleFate::kHeld);
  EXPECT_TRUE(e.holding(at(0.99)));
  EXPECT_FALSE(e.holding(at(1.01)));
  EXPECT_EQ(e.add(at(1.01), 50.0), SampleFate::kHeld);
  EXPECT_EQ(e.value(), 1.0);
}

// Given an estimate last fed 3 s ago (stale_after 2 s), then a far-off sample is taken as it is
// and, the old weight having decayed by 2^-6, it nearly replaces the value.
TEST(Ewma, AfterAnIdlePeriod_NextSampleIsTaken) {
  Ewma e({}, 0);
  e.add(at(0), 1.0);
  EXPECT_EQ(e.add(at(3.0), 50.0), SampleFate::kApplied);
  EXPECT_NEAR(e.value(), 50.0 - 49.0 * std::exp2(-6.0), 1e-9);
}

// Given a sample that itself averages over 2 s (a long write), then it is no spike: applied.
TEST(Ewma, SampleSpanningMoreThanTheHalfLife_IsNeverHeld) {
  Ewma e({}, 0);
  for (int i = 0; i < 10; ++i) e.add(at(i * 0.03), 1.0);
  EXPECT_EQ(e.add(at(0.30), 50.0, dur(2.0)), SampleFate::kApplied);
  EXPECT_NEAR(e.value(), 50.0 - 49.0 * std::exp2(-4.0), 1e-9);
}

TEST(Ewma, NonFiniteOrNegative_IsRejected) {
  Ewma e({}, 3.0);
  EXPECT_EQ(e.add(at(0), NAN), SampleFate::kRejected);
  EXPECT_EQ(e.add(at(0), INFINITY), SampleFate::kRejected);
  EXPECT_EQ(e.add(at(0), -1.0), SampleFate::kRejected);
  EXPECT_EQ(e.value(), 3.0);
  EXPECT_FALSE(e.has_samples());
}

}  // namespace
}  // namespace edgegrasp::edge_fw::offload
