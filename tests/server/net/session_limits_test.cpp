#include "edgegrasp/server/net/session_limits.hpp"

#include <gtest/gtest.h>

namespace en = edgegrasp::server::net;

TEST(SessionLimits, Descriptors_BothBudgetsCount) {
  en::SessionLimits l;
  l.max_connections = 16;
  l.max_pending = 32;
  EXPECT_EQ(en::connection_descriptors(l), 48U);
}

TEST(SessionLimits, FitToDescriptors_UnchangedWhenItFits) {
  en::SessionLimits l;
  l.max_connections = 16;
  l.max_pending = 32;
  const auto f = en::fit_to_descriptors(l, 48);
  EXPECT_EQ(f.max_connections, 16U);
  EXPECT_EQ(f.max_pending, 32U);
}

// A process limit of 128 (64 left after the reserve) with a pending budget of 1000: the pending
// budget shrinks to what is left, the established one stays.
TEST(SessionLimits, FitToDescriptors_PendingShrinksFirst) {
  en::SessionLimits l;
  l.max_connections = 16;
  l.max_pending = 1000;
  l.max_pending_per_source = 100;
  const auto f = en::fit_to_descriptors(l, 64);
  EXPECT_EQ(f.max_connections, 16U);
  EXPECT_EQ(f.max_pending, 48U);
  EXPECT_EQ(f.max_pending_per_source, 48U);
  EXPECT_LE(en::connection_descriptors(f), 64U);
}

TEST(SessionLimits, FitToDescriptors_ThenEstablishedKeepingOnePendingSlot) {
  en::SessionLimits l;  // 256 + 64
  const auto f = en::fit_to_descriptors(l, 100);
  EXPECT_EQ(f.max_connections, 99U);
  EXPECT_EQ(f.max_pending, 1U);
  EXPECT_EQ(f.max_pending_per_source, 1U);
  const auto tiny = en::fit_to_descriptors(l, 0);
  EXPECT_EQ(tiny.max_connections, 1U);
  EXPECT_EQ(tiny.max_pending, 1U);
}
