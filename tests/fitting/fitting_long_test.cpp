// Full-size statistical studies of the fitting module (label "long"; minutes, not seconds).
#include <gtest/gtest.h>

#include <thread>

#include "studies.hpp"

namespace rt = roughgas::fitting::test;

TEST(FittingLong, BootstrapCoverage200Ensembles) {
  // 200 ensembles x 16 replicas x 2000 samples, B = 200, default fit on the merged histogram.
  const auto c = rt::coverage_study(1.5, 200, 16, 2000, 200, 60, 6.0, 8080, 0);
  EXPECT_EQ(c.failed, 0);
  EXPECT_GE(c.fraction(c.in_percentile68), 0.60);
  EXPECT_LE(c.fraction(c.in_percentile68), 0.76);
  EXPECT_NEAR(c.se.mean / c.estimate.sd, 1.0, 0.15);
}

TEST(FittingLong, BootstrapCoverageRotationalAlpha) {
  const auto c = rt::coverage_study(1.92, 200, 16, 2000, 200, 200, 8.0, 9090, 0);
  EXPECT_EQ(c.failed, 0);
  EXPECT_GE(c.fraction(c.in_percentile68), 0.60);
  EXPECT_LE(c.fraction(c.in_percentile68), 0.76);
}

TEST(FittingLong, BiasAtThePapersAlphas) {
  for (double alpha : {1.0, 1.41, 1.92, 2.0}) {
    const auto s =
        rt::bias_study(alpha, 200, 20000, 200, 8.0, 1234 + static_cast<int>(alpha * 100), true);
    EXPECT_EQ(s.failed, 0);
    EXPECT_LT(std::abs(s.fit.mean), 0.2 * s.fit.sd) << alpha;  // 0.2: 3 sigma of the mean of 200
    EXPECT_GT(s.pull.sd, 0.85);
    EXPECT_LT(s.pull.sd, 1.15);
  }
}

TEST(FittingLong, StatisticsMdToyStudy1000Sets) {
  // docs/statistics.md: least squares +0.74 spread; Poisson likelihood +0.0015; unbinned +0.0018.
  const auto s = rt::bias_study(1.5, 1000, 20000, 60, 6.0, 4711, true);
  EXPECT_EQ(s.failed, 0);
  EXPECT_LT(std::abs(s.fit.mean), 0.1 * s.fit.sd);
  EXPECT_GT(s.least_sq.mean, 0.5 * s.least_sq.sd);
  EXPECT_GT(s.pull.sd, 0.9);
  EXPECT_LT(s.pull.sd, 1.1);
}
