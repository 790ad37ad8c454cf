// Growing toward target errors: the law error ∝ replicas^-1/2 of independent replicas.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "analysis/target.hpp"

namespace {

using namespace roughgas;

TEST(TargetExtrapolation, AnExactInverseSqrtErrorGivesTheExactReplicaCount) {
  // error(n) = c / sqrt(n): from any n, the count for the error at m is m.
  const double c = 0.37;
  for (int n : {2, 8, 30})
    for (int m : {4, 50, 1000})
      EXPECT_NEAR(analysis::replicas_for_error(n, c / std::sqrt(n), c / std::sqrt(m)), m, 1e-9 * m);
}

TEST(TargetExtrapolation, HalvingTheErrorCostsFourTimesTheCpu) {
  EXPECT_DOUBLE_EQ(analysis::cost_for_error(12.5, 0.2, 0.1), 50.0);
  EXPECT_DOUBLE_EQ(analysis::cost_for_error(12.5, 0.1, 0.1), 12.5);
}

TEST(TargetExtrapolation, AnUnusableErrorDoublesTheEnsemble) {
  EXPECT_EQ(analysis::replicas_for_error(8, std::numeric_limits<double>::infinity(), 0.1), 16);
  EXPECT_EQ(analysis::replicas_for_error(8, NAN, 0.1), 16);
  EXPECT_EQ(analysis::replicas_for_error(8, 0.2, 0.0), 16);
}

analysis::Summary summary_with(double value, double error) {
  analysis::Summary s;
  analysis::Observable o;
  o.value = value;
  o.error = error;
  s.observables["T_tr"] = o;
  return s;
}

TEST(TargetCheck, ARelativeTargetIsAPercentOfTheValue) {
  // T_tr = 2 with error 0.04; 1 % wanted is 0.02: not met, and (0.04/0.02)^2 = 4 times n.
  const auto c = analysis::check_targets({{"T_tr", 1.0, true}}, summary_with(2.0, 0.04), 10);
  ASSERT_EQ(c.items.size(), 1u);
  EXPECT_DOUBLE_EQ(c.items[0].wanted, 0.02);
  EXPECT_EQ(c.items[0].wanted_text, "1%");
  EXPECT_FALSE(c.items[0].met);
  EXPECT_FALSE(c.all_met);
  EXPECT_NEAR(c.need, 40.0, 1e-9);
}

TEST(TargetCheck, AMetTargetNeedsNoMoreReplicas) {
  const auto c = analysis::check_targets({{"T_tr", 0.05, false}}, summary_with(2.0, 0.04), 10);
  EXPECT_TRUE(c.items[0].met);
  EXPECT_TRUE(c.all_met);
  EXPECT_EQ(c.need, 10.0);
}

TEST(TargetCheck, AnObservableTheSceneDoesNotMeasureHoldsNothingUp) {
  const auto c = analysis::check_targets({{"T_tr", 0.05, false}, {"T_rot", 0.01, false}},
                                         summary_with(2.0, 0.04), 10);
  ASSERT_EQ(c.items.size(), 2u);
  EXPECT_FALSE(c.items[1].met);
  EXPECT_TRUE(c.all_met);
  EXPECT_EQ(c.need, 10.0);
}

TEST(NextBatch, TenPercentBeyondThePredictionInWholeRoundsOfThreadsAtMostFourTimes) {
  EXPECT_EQ(analysis::next_batch(40.0, 20, 4, 1000), 44);   // 1.1 x 40, a multiple of 4
  EXPECT_EQ(analysis::next_batch(41.0, 10, 4, 1000), 40);   // 4n = 40 caps 45.1
  EXPECT_EQ(analysis::next_batch(400.0, 10, 3, 1000), 42);  // 4n = 40, rounded up to 3s
  EXPECT_EQ(analysis::next_batch(400.0, 10, 4, 25), 25);    // run.max_replicas
  EXPECT_EQ(analysis::next_batch(10.0, 10, 1, 100), 11);    // always at least one more
}

}  // namespace
