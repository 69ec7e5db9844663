#include "edgegrasp/server/support/log_throttle.hpp"

#include <gtest/gtest.h>

using edgegrasp::server::support::LogThrottle;
using namespace std::chrono_literals;

TEST(LogThrottle, FirstEventPassesWithNothingHeldBack) {
  LogThrottle t(1000ms);
  const auto now = LogThrottle::Clock::now();
  ASSERT_TRUE(t.admit(now).has_value());
  EXPECT_EQ(*t.admit(now + 1000ms), 0U);
}

TEST(LogThrottle, EventsWithinTheIntervalAreCountedAndReportedWithTheNextOne) {
  LogThrottle t(1000ms);
  const auto t0 = LogThrottle::Clock::now();
  ASSERT_TRUE(t.admit(t0).has_value());
  for (int i = 1; i <= 999; ++i) EXPECT_FALSE(t.admit(t0 + std::chrono::milliseconds(i)));
  const auto next = t.admit(t0 + 1000ms);
  ASSERT_TRUE(next.has_value());
  EXPECT_EQ(*next, 999U);
  EXPECT_EQ(t.suppressed_total(), 999U);
  // The window restarts at the admitted event.
  EXPECT_FALSE(t.admit(t0 + 1500ms));
  EXPECT_EQ(*t.admit(t0 + 2000ms), 1U);
}

// A flood of 100 000 events over 4 s lets through one line a second, not 100 000.
TEST(LogThrottle, FloodIsBoundedByTheInterval) {
  LogThrottle t(1000ms);
  const auto t0 = LogThrottle::Clock::now();
  int admitted = 0;
  for (int i = 0; i < 100000; ++i) {
    if (t.admit(t0 + std::chrono::microseconds(i * 40))) ++admitted;
  }
  EXPECT_EQ(admitted, 4);
}
