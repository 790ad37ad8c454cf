#include "fitting/bootstrap.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>
#include <stdexcept>
#include <vector>

namespace rf = roughgas::fitting;

namespace {

std::vector<double> replica_values(int n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> d(1.0, 0.5);
  std::vector<double> v(static_cast<std::size_t>(n));
  for (auto& x : v) x = d(rng);
  return v;
}

rf::ReplicaStatistic weighted_mean(const std::vector<double>& v) {
  return [&v](std::span<const int> m) {
    double s = 0.0, w = 0.0;
    for (std::size_t i = 0; i < v.size(); ++i) {
      s += m[i] * v[i];
      w += m[i];
    }
    return s / w;
  };
}

bool same_bits(double a, double b) {
  return std::memcmp(&a, &b, sizeof a) == 0;
}

void expect_identical(const rf::BootstrapResult& a, const rf::BootstrapResult& b) {
  ASSERT_EQ(a.resamples.size(), b.resamples.size());
  for (std::size_t i = 0; i < a.resamples.size(); ++i) {
    ASSERT_TRUE(same_bits(a.resamples[i], b.resamples[i])) << i;
  }
  for (auto [x, y] : {std::pair{a.estimate, b.estimate},
                      {a.standard_error, b.standard_error},
                      {a.bias, b.bias},
                      {a.percentile_68.lo, b.percentile_68.lo},
                      {a.percentile_68.hi, b.percentile_68.hi},
                      {a.bca_68.lo, b.bca_68.lo},
                      {a.bca_68.hi, b.bca_68.hi},
                      {a.bca_95.lo, b.bca_95.lo},
                      {a.basic_95.hi, b.basic_95.hi},
                      {a.z0, b.z0},
                      {a.acceleration, b.acceleration}}) {
    EXPECT_TRUE(same_bits(x, y));
  }
  EXPECT_EQ(a.bca_valid, b.bca_valid);
  EXPECT_EQ(a.note, b.note);
}

}  // namespace

TEST(Bootstrap, MeanOfReplicasHasTheTextbookError) {
  const int n = 40;
  const auto v = replica_values(n, 11);
  const auto res = rf::bootstrap(n, weighted_mean(v), 1999, 7);
  ASSERT_TRUE(res.ok) << res.note;
  double m = 0.0, s2 = 0.0;
  for (double x : v) m += x;
  m /= n;
  for (double x : v) s2 += (x - m) * (x - m);
  const double se = std::sqrt(s2 / n) / std::sqrt(n);  // plug-in SE of the mean
  EXPECT_NEAR(res.estimate, m, 1e-14);
  EXPECT_NEAR(res.standard_error / se, 1.0, 0.05);
  EXPECT_NEAR(res.bias, 0.0, 0.2 * se);
  EXPECT_EQ(res.n_valid, 1999);
  EXPECT_EQ(res.n_failed, 0);
  EXPECT_TRUE(res.bca_valid) << res.note;
  EXPECT_TRUE(res.percentile_68.contains(m));
  EXPECT_TRUE(res.bca_68.contains(m));
  EXPECT_NEAR(res.percentile_68.hi - res.percentile_68.lo, 2.0 * se, 0.2 * se);
  EXPECT_NEAR(res.percentile_95.hi - res.percentile_95.lo, 3.92 * se, 0.4 * se);
  EXPECT_LT(res.percentile_95.lo, res.percentile_68.lo);
  EXPECT_EQ(res.jackknife.size(), static_cast<std::size_t>(n));
}

TEST(Bootstrap, DeterministicAcrossThreadCounts) {
  const int n = 16;
  const auto v = replica_values(n, 3);
  // A skewed statistic so that BCa is non-trivial.
  auto stat = [&](std::span<const int> m) { return std::exp(3.0 * weighted_mean(v)(m)); };
  const auto one = rf::bootstrap(n, stat, 999, 42, 1);
  const auto three = rf::bootstrap(n, stat, 999, 42, 3);
  const auto many = rf::bootstrap(n, stat, 999, 42, 8);
  ASSERT_TRUE(one.bca_valid) << one.note;
  expect_identical(one, three);
  expect_identical(one, many);
  // Another seed gives another result.
  const auto other = rf::bootstrap(n, stat, 999, 43, 1);
  EXPECT_FALSE(same_bits(one.standard_error, other.standard_error));
}

TEST(Bootstrap, ResampleMultiplicitiesSumToTheReplicaCount) {
  const int n = 9;
  std::vector<int> seen_sums;
  auto stat = [&](std::span<const int> m) {
    int s = 0;
    for (int k : m) {
      EXPECT_GE(k, 0);
      s += k;
    }
    seen_sums.push_back(s);
    return static_cast<double>(m[0]);
  };
  const auto res = rf::bootstrap(n, stat, 200, 5, 1);
  ASSERT_EQ(seen_sums.size(), 1u + 200u + 9u);
  EXPECT_EQ(seen_sums[0], n);  // full sample
  for (std::size_t i = 1; i <= 200; ++i) EXPECT_EQ(seen_sums[i], n);
  for (std::size_t i = 201; i < seen_sums.size(); ++i) EXPECT_EQ(seen_sums[i], n - 1);
  // Multiplicity of replica 0 is Binomial(n, 1/n): mean 1.
  EXPECT_NEAR(res.mean, 1.0, 0.2);
}

TEST(Bootstrap, DegenerateFallsBackToPercentileWithANote) {
  const auto res = rf::bootstrap(
      12, [](std::span<const int>) { return 42.0; }, 300, 1);
  ASSERT_TRUE(res.ok);
  EXPECT_FALSE(res.bca_valid);
  EXPECT_NE(res.note.find("BCa undefined"), std::string::npos) << res.note;
  EXPECT_EQ(res.bca_68.lo, res.percentile_68.lo);
  EXPECT_EQ(res.bca_68.hi, res.percentile_68.hi);
  EXPECT_EQ(res.bca_95.lo, res.percentile_95.lo);
  EXPECT_EQ(res.standard_error, 0.0);
  EXPECT_EQ(res.z0, 0.0);
  EXPECT_EQ(res.acceleration, 0.0);
  EXPECT_TRUE(std::isfinite(res.standard_error));
}

TEST(Bootstrap, AllJackknifeValuesEqualFallsBack) {
  // The statistic ignores which replica is left out but still varies under resampling.
  auto stat = [](std::span<const int> m) {
    int mx = 0;
    for (int k : m) mx = std::max(mx, k);
    return static_cast<double>(mx);
  };
  const auto res = rf::bootstrap(10, stat, 400, 9);
  ASSERT_TRUE(res.ok);
  EXPECT_FALSE(res.bca_valid);
  EXPECT_NE(res.note.find("BCa undefined"), std::string::npos) << res.note;
  EXPECT_EQ(res.bca_68.lo, res.percentile_68.lo);
}

TEST(Bootstrap, FailedResamplesAreExcludedAndCounted) {
  const int n = 10;
  const auto v = replica_values(n, 8);
  auto stat = [&](std::span<const int> m) {
    if (m[0] == 0) throw std::runtime_error("replica 0 missing");
    if (m[1] == 3) return std::numeric_limits<double>::quiet_NaN();
    return weighted_mean(v)(m);
  };
  const auto res = rf::bootstrap(n, stat, 500, 2, 2);
  ASSERT_TRUE(res.ok);
  EXPECT_GT(res.n_failed, 100);  // P(m0 = 0) = 0.9^10 = 0.35
  EXPECT_EQ(res.n_valid + res.n_failed, 500);
  EXPECT_EQ(static_cast<int>(res.resamples.size()), res.n_valid);
  EXPECT_EQ(res.n_jackknife_failed, 1);
  EXPECT_FALSE(res.bca_valid);
  EXPECT_NE(res.note.find("failed"), std::string::npos);
}

TEST(Bootstrap, FullSampleFailureIsReported) {
  const auto res = rf::bootstrap(
      5, [](std::span<const int>) -> double { throw std::runtime_error("no"); }, 50, 1);
  EXPECT_FALSE(res.ok);
  EXPECT_FALSE(res.note.empty());
  EXPECT_EQ(res.n_failed, 50);
}

TEST(Bootstrap, QuantileType7) {
  const std::vector<double> s = {1.0, 2.0, 3.0, 4.0};
  EXPECT_DOUBLE_EQ(rf::quantile_sorted(s, 0.0), 1.0);
  EXPECT_DOUBLE_EQ(rf::quantile_sorted(s, 1.0), 4.0);
  EXPECT_DOUBLE_EQ(rf::quantile_sorted(s, 0.5), 2.5);
  EXPECT_DOUBLE_EQ(rf::quantile_sorted(s, 1.0 / 3.0), 2.0);
}
