// The cost scaling fit: a power law y = A x^b in log-log least squares.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "analysis/power_law.hpp"

namespace {

using roughgas::analysis::fit_power_law;

TEST(PowerLaw, RecoversAKnownExponentAndPrefactor) {
  std::vector<double> x, y;
  for (double c : {1.0, 2.0, 4.0, 8.0, 16.0}) x.push_back(c), y.push_back(3.0 * std::pow(c, -0.5));
  const auto l = fit_power_law(x, y);
  EXPECT_EQ(l.points, 5);
  EXPECT_NEAR(l.exponent, -0.5, 1e-12);
  EXPECT_NEAR(l.log_prefactor, std::log(3.0), 1e-12);
  EXPECT_NEAR(l.exponent_error, 0.0, 1e-7);  // exact points: no residual
}

TEST(PowerLaw, ScatterGivesAnExponentErrorThatCoversTheTrueExponent) {
  // y = x^-1 times alternating factors e^{±0.1}: the fit's error is of the scatter's size.
  std::vector<double> x, y;
  for (int i = 0; i < 8; ++i) {
    x.push_back(std::pow(2.0, i));
    y.push_back(std::pow(2.0, -i) * std::exp(i % 2 ? 0.1 : -0.1));
  }
  const auto l = fit_power_law(x, y);
  ASSERT_TRUE(std::isfinite(l.exponent_error));
  EXPECT_GT(l.exponent_error, 0.0);
  EXPECT_LT(std::abs(l.exponent + 1.0), 3 * l.exponent_error);
}

TEST(PowerLaw, TwoPointsHaveNoErrorAndEqualAbscissaeNoSlope) {
  const auto two = fit_power_law(std::vector<double>{1, 4}, std::vector<double>{2, 1});
  EXPECT_NEAR(two.exponent, -0.5, 1e-12);
  EXPECT_TRUE(std::isnan(two.exponent_error));
  const auto flat = fit_power_law(std::vector<double>{2, 2, 2}, std::vector<double>{1, 2, 3});
  EXPECT_EQ(flat.exponent, 0.0);
}

}  // namespace
