#include "edgegrasp/edge_fw/offload/throughput_estimator.hpp"

#include <gtest/gtest.h>

#include "link_sim.hpp"

namespace edgegrasp::edge_fw::offload {
namespace {

using test::at;
using test::dur;
using test::kMbit;

WriteSample write_at_rate(std::size_t bytes, double bytes_per_s) {
  WriteSample w;
  w.bytes = bytes;
  w.elapsed = dur(static_cast<double>(bytes) / bytes_per_s);
  return w;
}

TEST(ThroughputEstimator, NoSamples_UsesThePrior) {
  const ThroughputEstimator t;
  EXPECT_DOUBLE_EQ(t.estimate(at(0)).bytes_per_s, ThroughputConfig{}.prior_bytes_per_s);
  EXPECT_EQ(t.estimate(at(0)).source, ThroughputSource::kPrior);
}

// Given 15000-byte writes at 20 Mbit/s with ±10 % jitter on their duration, 30 per second, then
// after 3 s the estimate is within 3 % of 20 Mbit/s.
TEST(ThroughputEstimator, ConstantRateWrites_ConvergeToTheRate) {
  ThroughputEstimator t;
  test::Jitter j(3);
  for (int i = 0; i < 90; ++i) {
    WriteSample w = write_at_rate(15000, 20 * kMbit);
    w.elapsed = dur(seconds(w.elapsed) * j.factor(0.1));
    t.on_write(at(i / 30.0), w);
  }
  const ThroughputEstimate e = t.estimate(at(3.0));
  EXPECT_NEAR(e.bytes_per_s, 20 * kMbit, 0.03 * 20 * kMbit);
  EXPECT_EQ(e.source, ThroughputSource::kWrite);
}

// Given the rate halves while writes arrive every 33 ms, then the transfer time per byte closes
// half the gap per half-life (0.5 s): 75 % after 1 s, within 10 % of the new rate after 1.5 s
// (a 2x change is no outlier, so nothing holds it back).
TEST(ThroughputEstimator, RateHalves_FollowedAtTheHalfLife) {
  ThroughputEstimator t;
  double now = 0;
  for (; now < 3.0; now += 1 / 30.0) t.on_write(at(now), write_at_rate(15000, 20 * kMbit));
  const double change = now;
  for (; now < change + 1.0; now += 1 / 30.0) {
    t.on_write(at(now), write_at_rate(15000, 10 * kMbit));
  }
  // s/B: 1/20 → 1/10 per Mbit; 75 % of the way is 0.0875, i.e. 11.43 Mbit/s.
  EXPECT_NEAR(t.estimate(at(now)).bytes_per_s, kMbit / 0.0875, 0.2 * kMbit);
  for (; now < change + 1.5; now += 1 / 30.0) {
    t.on_write(at(now), write_at_rate(15000, 10 * kMbit));
  }
  EXPECT_NEAR(t.estimate(at(now)).bytes_per_s, 10 * kMbit, 1 * kMbit);
}

TEST(ThroughputEstimator, AbsorbedShortWrite_IsNoSample) {
  ThroughputEstimator t;
  WriteSample w;
  w.bytes = 15000;
  w.elapsed = std::chrono::microseconds(40);  // the socket buffer took it
  EXPECT_EQ(t.on_write(at(0), w), SampleFate::kRejected);
  EXPECT_EQ(t.estimate(at(0)).source, ThroughputSource::kPrior);
}

TEST(ThroughputEstimator, DrainedShortWrite_IsASample) {
  ThroughputEstimator t;
  WriteSample w;
  w.bytes = 15000;
  w.elapsed = std::chrono::microseconds(120);
  w.drained = true;  // measured until SIOCOUTQ reached 0
  EXPECT_EQ(t.on_write(at(0), w), SampleFate::kApplied);
  EXPECT_NEAR(t.estimate(at(0)).bytes_per_s, 125e6, 1e3);
}

// Given a write that waited behind 15000 bytes already queued, then those bytes count: 30000
// bytes in 24 ms is 10 Mbit/s, not the 5 Mbit/s its own 15000 bytes would say.
TEST(ThroughputEstimator, BytesQueuedAhead_AreCounted) {
  ThroughputEstimator t;
  WriteSample w;
  w.bytes = 15000;
  w.queued_before = 15000;
  w.elapsed = std::chrono::milliseconds(24);
  t.on_write(at(0), w);
  EXPECT_NEAR(t.estimate(at(0)).bytes_per_s, 10 * kMbit, 1.0);
}

TEST(ThroughputEstimator, FreshDeliveryRate_WinsOverWrites) {
  ThroughputEstimator t;
  t.on_write(at(0), write_at_rate(15000, 5 * kMbit));
  t.on_delivery_rate(at(0.1), 8 * kMbit, false);
  EXPECT_EQ(t.estimate(at(0.2)).source, ThroughputSource::kDelivery);
  EXPECT_NEAR(t.estimate(at(0.2)).bytes_per_s, 8 * kMbit, 1.0);
}

// Given a delivery rate older than delivery_fresh_for and a newer write, then the write wins.
TEST(ThroughputEstimator, StaleDeliveryRate_YieldsToANewerWrite) {
  ThroughputEstimator t;
  t.on_delivery_rate(at(0), 8 * kMbit, false);
  t.on_write(at(1.5), write_at_rate(15000, 5 * kMbit));
  EXPECT_EQ(t.estimate(at(1.6)).source, ThroughputSource::kWrite);
  EXPECT_NEAR(t.estimate(at(1.6)).bytes_per_s, 5 * kMbit, 1.0);
}

TEST(ThroughputEstimator, AppLimitedDeliveryRate_OnlyRaisesTheEstimate) {
  ThroughputEstimator t;
  t.on_write(at(0), write_at_rate(15000, 5 * kMbit));
  t.on_delivery_rate(at(0.1), 2 * kMbit, true);  // a lower bound below the estimate: no effect
  EXPECT_NEAR(t.estimate(at(0.2)).bytes_per_s, 5 * kMbit, 1.0);
  ThroughputEstimator u;
  u.on_write(at(0), write_at_rate(15000, 5 * kMbit));
  u.on_delivery_rate(at(0.1), 9 * kMbit, true);  // the link carried at least 9 Mbit/s
  EXPECT_NEAR(u.estimate(at(0.2)).bytes_per_s, 9 * kMbit, 1.0);
  EXPECT_EQ(u.estimate(at(0.2)).source, ThroughputSource::kDeliveryLowerBound);
  EXPECT_NEAR(u.estimate(at(2.0)).bytes_per_s, 5 * kMbit, 1.0);  // bound no longer fresh
}

// Given only writes too short to measure (a fast link), when a frame's answer shows its 15000
// bytes crossed within 5 ms, then the estimate is at least 3 MB/s, and no longer once a direct
// sample is newer than the bound.
TEST(ThroughputEstimator, FrameBound_RaisesTheEstimateUntilADirectSampleIsNewer) {
  ThroughputEstimator t;
  t.on_transfer_bound(at(0), 15000, std::chrono::milliseconds(5));
  EXPECT_NEAR(t.estimate(at(0.1)).bytes_per_s, 3e6, 1.0);
  EXPECT_EQ(t.estimate(at(0.1)).source, ThroughputSource::kFrameLowerBound);
  t.on_write(at(0.2), write_at_rate(15000, 1 * kMbit));  // the link dropped after that frame
  EXPECT_NEAR(t.estimate(at(0.3)).bytes_per_s, 1 * kMbit, 1.0);
}

TEST(ThroughputEstimator, FrameBoundBelowAMillisecond_IsIgnored) {
  ThroughputEstimator t;
  t.on_transfer_bound(at(0), 15000, std::chrono::microseconds(300));
  EXPECT_EQ(t.estimate(at(0)).source, ThroughputSource::kPrior);
}

// Given 10 Mbit/s measured, when a 15000-byte write is still pending after 100 ms (at most
// 1.2 Mbit/s), then the estimate drops at once; a pending write consistent with the estimate
// changes nothing.
TEST(ThroughputEstimator, PendingWrite_LowersTheEstimateOnlyWhenItIsSlower) {
  ThroughputEstimator t;
  for (int i = 0; i < 30; ++i) t.on_write(at(i / 30.0), write_at_rate(15000, 10 * kMbit));
  EXPECT_EQ(t.on_write_pending(at(1.01), 15000, std::chrono::milliseconds(5)),
            SampleFate::kRejected);
  EXPECT_NEAR(t.estimate(at(1.01)).bytes_per_s, 10 * kMbit, 0.01 * kMbit);
  t.on_write_pending(at(1.1), 15000, std::chrono::milliseconds(100));
  t.on_write_pending(at(1.2), 15000, std::chrono::milliseconds(200));
  EXPECT_LT(t.estimate(at(1.2)).bytes_per_s, 1.5 * kMbit);
}

}  // namespace
}  // namespace edgegrasp::edge_fw::offload
