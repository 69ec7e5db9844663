#include "edgegrasp/server/metrics/histogram.hpp"

#include <gtest/gtest.h>

#include <stdexcept>
#include <thread>
#include <vector>

#include "edgegrasp/server/metrics/prometheus_text.hpp"

namespace em = edgegrasp::server::metrics;

TEST(Histogram, CumulativeBuckets_ValueOnBoundCountsInThatBucket) {
  em::Histogram h({0.1, 0.5, 1.0});
  h.observe(0.05);
  h.observe(0.1);  // le="0.1" is inclusive
  h.observe(0.7);
  h.observe(3.0);
  const auto s = h.snapshot();
  ASSERT_EQ(s.cumulative.size(), 4U);
  EXPECT_EQ(s.cumulative[0], 2U);
  EXPECT_EQ(s.cumulative[1], 2U);
  EXPECT_EQ(s.cumulative[2], 3U);
  EXPECT_EQ(s.cumulative[3], 4U);
  EXPECT_EQ(s.count, 4U);
  EXPECT_NEAR(s.sum, 3.85, 1e-6);
}

TEST(Histogram, Constructor_RejectsUnsortedBounds) {
  EXPECT_THROW(em::Histogram({1.0, 0.5}), std::invalid_argument);
  EXPECT_THROW(em::Histogram({1.0, 1.0}), std::invalid_argument);
}

// Given 4 threads observing 10 000 values each, when snapshotted, then no observation is lost.
TEST(Histogram, Observe_ConcurrentThreadsLoseNothing) {
  em::Histogram h(em::Histogram::latency_buckets());
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t) {
    threads.emplace_back([&h] {
      for (int i = 0; i < 10000; ++i) h.observe(0.002);
    });
  }
  for (auto& t : threads) t.join();
  const auto s = h.snapshot();
  EXPECT_EQ(s.count, 40000U);
  EXPECT_NEAR(s.sum, 80.0, 1e-3);
}

TEST(PrometheusText, EscapeLabelValue_EscapesQuoteBackslashNewline) {
  EXPECT_EQ(em::escape_label_value("a\"b\\c\nd"), "a\\\"b\\\\c\\nd");
  EXPECT_EQ(em::escape_label_value("robot-1"), "robot-1");
}

TEST(PrometheusText, Render_HasPerDeviceCountersAndHistograms) {
  em::ServerMetrics m;
  m.frame_in("robot-1");
  m.frame_in("robot-1");
  m.frame_dropped("robot-1");
  m.frame_in("robot-2");
  m.total_seconds.observe(0.04);
  const auto text = em::render_prometheus(m);
  EXPECT_NE(text.find("edgegrasp_frames_received_total{device=\"robot-1\"} 2\n"),
            std::string::npos);
  EXPECT_NE(text.find("edgegrasp_frames_dropped_total{device=\"robot-1\"} 1\n"), std::string::npos);
  EXPECT_NE(text.find("edgegrasp_frames_received_total{device=\"robot-2\"} 1\n"),
            std::string::npos);
  EXPECT_NE(text.find("edgegrasp_total_seconds_bucket{le=\"0.05\"} 1\n"), std::string::npos);
  EXPECT_NE(text.find("edgegrasp_total_seconds_bucket{le=\"0.035\"} 0\n"), std::string::npos);
  EXPECT_NE(text.find("edgegrasp_total_seconds_count 1\n"), std::string::npos);
}
