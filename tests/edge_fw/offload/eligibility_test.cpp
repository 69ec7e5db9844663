#include "edgegrasp/edge_fw/offload/eligibility.hpp"

#include <gtest/gtest.h>

#include <array>

namespace edgegrasp::edge_fw::offload {
namespace {

// The model card's points: original 94 %; latent0..3 at 96/91/93/79 %.
constexpr std::array<double, 4> kAccuracy{0.96, 0.91, 0.93, 0.79};
constexpr std::array<double, 4> kPredicted{0.080, 0.075, 0.072, 0.070};

// Given a margin of 0.02 below the original 0.94, then 0.93 and 0.96 are eligible, 0.91 and 0.79
// are not (0.92 is the bound: included).
TEST(Eligibility, BelowTheMargin_IsExcluded) {
  std::array<bool, 4> eligible{};
  const std::array<bool, 4> available{true, true, true, true};
  const Eligibility e =
      evaluate_eligibility(0.94, 0.02, kAccuracy, available, kPredicted, eligible);
  EXPECT_EQ(eligible, (std::array<bool, 4>{true, false, true, false}));
  EXPECT_EQ(e.eligible_count, 2u);
  EXPECT_TRUE(accurate_enough(0.92, 0.94, 0.02));
}

TEST(Eligibility, Unavailable_IsExcluded) {
  std::array<bool, 4> eligible{};
  const std::array<bool, 4> available{false, true, true, true};
  evaluate_eligibility(0.94, 0.02, kAccuracy, available, kPredicted, eligible);
  EXPECT_EQ(eligible, (std::array<bool, 4>{false, false, true, false}));
}

// Given an original accuracy no option comes within the margin of, then nothing is eligible and
// the fallback is the most accurate available option.
TEST(Eligibility, NothingEligible_FallsBackToTheMostAccurateAvailable) {
  std::array<bool, 4> eligible{};
  const std::array<bool, 4> available{false, true, true, true};
  const Eligibility e =
      evaluate_eligibility(0.99, 0.02, kAccuracy, available, kPredicted, eligible);
  EXPECT_EQ(e.eligible_count, 0u);
  EXPECT_EQ(e.fallback, 2u);  // 0.96 is unavailable; 0.93 is the best left
}

TEST(Eligibility, AccuracyTie_FallsBackToTheFaster) {
  std::array<bool, 3> eligible{};
  const std::array<double, 3> accuracy{0.9, 0.9, 0.8};
  const std::array<double, 3> predicted{0.2, 0.1, 0.05};
  const Eligibility e = evaluate_eligibility(
      0.99, 0.02, accuracy, std::array<bool, 3>{true, true, true}, predicted, eligible);
  EXPECT_EQ(e.fallback, 1u);
}

TEST(Eligibility, NothingAvailable_FallsBackToTheMostAccurateConfigured) {
  std::array<bool, 4> eligible{};
  const std::array<bool, 4> none{false, false, false, false};
  const Eligibility e = evaluate_eligibility(0.94, 0.02, kAccuracy, none, kPredicted, eligible);
  EXPECT_EQ(e.eligible_count, 0u);
  EXPECT_EQ(e.fallback, 0u);
}

}  // namespace
}  // namespace edgegrasp::edge_fw::offload
