#include "fitting/bootstrap.hpp"
#include "fitting/work_context.hpp"

#include <gtest/gtest.h>

#include <atomic>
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
  const auto res = rf::bootstrap(n, weighted_mean(v), 1999, 7, 1, nullptr, 0.0);  // all 1999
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
  const auto res = rf::bootstrap(n, stat, 200, 5, 1, nullptr, 0.0);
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
  const auto res = rf::bootstrap(n, stat, 500, 2, 2, nullptr, 0.0);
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

TEST(Bootstrap, AdaptiveStopsWhenTheErrorOfTheErrorIsBelowTheTarget) {
  const int n = 40;
  const auto v = replica_values(n, 21);
  const auto res = rf::bootstrap(n, weighted_mean(v), 1999, 7, 2);
  ASSERT_TRUE(res.ok) << res.note;
  // A mean is nearly Gaussian: the SD of B values has relative error ~ 1/sqrt(2B), so 5 %
  // needs about 200 resamples; the batches overshoot by at most one step and 10 %.
  EXPECT_LE(res.error_of_error, rf::kDefaultErrorOfError);
  EXPECT_GE(res.n_resamples, 150);
  EXPECT_LE(res.n_resamples, 500);
  EXPECT_EQ(res.max_resamples, 1999);
  EXPECT_EQ(res.n_valid, res.n_resamples);
  double m = 0.0, s2 = 0.0;
  for (double x : v) m += x;
  m /= n;
  for (double x : v) s2 += (x - m) * (x - m);
  const double se = std::sqrt(s2 / n) / std::sqrt(n);
  // Within 3 of its own (5 %) errors of the plug-in SE.
  EXPECT_NEAR(res.standard_error / se, 1.0, 0.15);
  // A tighter target takes more resamples.
  const auto tight = rf::bootstrap(n, weighted_mean(v), 1999, 7, 2, nullptr, 0.025);
  EXPECT_GT(tight.n_resamples, 2 * res.n_resamples);
  EXPECT_LE(tight.error_of_error, 0.025);
}

TEST(Bootstrap, AdaptiveIsBitIdenticalForAnyThreadCount) {
  const int n = 12;
  const auto v = replica_values(n, 5);
  auto stat = [&](std::span<const int> m) { return std::exp(2.0 * weighted_mean(v)(m)); };
  const auto one = rf::bootstrap(n, stat, 1999, 3, 1);
  const auto two = rf::bootstrap(n, stat, 1999, 3, 2);
  const auto five = rf::bootstrap(n, stat, 1999, 3, 5);
  EXPECT_LT(one.n_resamples, 1999);
  EXPECT_EQ(one.n_resamples, two.n_resamples);
  EXPECT_EQ(one.n_resamples, five.n_resamples);
  expect_identical(one, two);
  expect_identical(one, five);
  // The first B resamples are those of a fixed-count bootstrap of B: only the stop adapts.
  const auto fixed = rf::bootstrap(n, stat, one.n_resamples, 3, 1, nullptr, 0.0);
  expect_identical(one, fixed);
}

TEST(Bootstrap, ErrorOfTheStandardDeviationOfGaussianValues) {
  std::mt19937_64 rng(4);
  std::normal_distribution<double> d(0.0, 2.0);
  std::vector<double> x(20000);
  for (auto& e : x) e = d(rng);
  // Var(s)/s^2 = 1/(2(B-1)) for Gaussian data.
  EXPECT_NEAR(rf::sd_relative_error(x) / std::sqrt(1.0 / (2.0 * (x.size() - 1))), 1.0, 0.05);
  // Uniform data (kurtosis 1.8): 0.5 sqrt(0.8 / B).
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (auto& e : x) e = u(rng);
  EXPECT_NEAR(rf::sd_relative_error(x) / (0.5 * std::sqrt(0.8 / x.size())), 1.0, 0.05);
  EXPECT_EQ(rf::sd_relative_error(std::vector<double>(10, 3.0)), 0.0);
}

TEST(Bootstrap, ProgressReachesTheResamplesRun) {
  std::vector<std::pair<int, int>> seen;
  const rf::WorkScope scope(2, [&](std::string_view step, int done, int total) {
    EXPECT_EQ(step, "bootstrap");
    seen.emplace_back(done, total);
  });
  const auto v = replica_values(10, 1);
  const auto res = rf::bootstrap(10, weighted_mean(v), 999, 1, 2);
  ASSERT_FALSE(seen.empty());
  EXPECT_EQ(seen.back().first, res.n_resamples);
  for (const auto& [done, total] : seen) EXPECT_LE(done, total);
}

TEST(Bootstrap, ManyUnitsUseAGroupedJackknifeWithTheSameAcceleration) {
  // The mean of n = 256 exponential values (skewness 2): a = skewness / (6 sqrt(n)) = 1/48.
  // 32 groups estimate the same number; their scatter, averaged over 40 data sets, is small.
  const int n = 256;
  double sum_a = 0, sum_a2 = 0;
  const int sets = 40;
  for (int k = 0; k < sets; ++k) {
    std::mt19937_64 rng(100 + k);
    std::exponential_distribution<double> d(1.0);
    std::vector<double> v(n);
    for (auto& x : v) x = d(rng);
    int calls = 0;
    auto stat = [&](std::span<const int> m) {
      ++calls;
      return weighted_mean(v)(m);
    };
    const auto res = rf::bootstrap(n, stat, 100, 2 + k, 1, nullptr, 0.0);
    ASSERT_EQ(res.jackknife.size(), rf::kJackknifeGroupsBeyond);
    ASSERT_EQ(calls, 1 + 100 + static_cast<int>(rf::kJackknifeGroupsBeyond));
    sum_a += res.acceleration;
    sum_a2 += res.acceleration * res.acceleration;
  }
  const double mean = sum_a / sets;
  const double se = std::sqrt((sum_a2 / sets - mean * mean) / (sets - 1));
  EXPECT_NEAR(mean, 1.0 / 48.0, 3.0 * se + 0.002) << "se " << se;
}

TEST(Bootstrap, QuantileType7) {
  const std::vector<double> s = {1.0, 2.0, 3.0, 4.0};
  EXPECT_DOUBLE_EQ(rf::quantile_sorted(s, 0.0), 1.0);
  EXPECT_DOUBLE_EQ(rf::quantile_sorted(s, 1.0), 4.0);
  EXPECT_DOUBLE_EQ(rf::quantile_sorted(s, 0.5), 2.5);
  EXPECT_DOUBLE_EQ(rf::quantile_sorted(s, 1.0 / 3.0), 2.0);
}

// The leave-one-out jackknife of a mean is exactly the textbook s / sqrt(n); with equal groups
// of k units it is the SD of the group means over sqrt(G), i.e. s_g / sqrt(G).
TEST(Jackknife, OfAMeanIsTheTextbookError) {
  const auto v = replica_values(24, 11);
  const auto stat = weighted_mean(v);
  double mean = 0.0;
  for (double x : v) mean += x;
  mean /= 24.0;
  double ss = 0.0;
  for (double x : v) ss += (x - mean) * (x - mean);
  std::vector<int> one_each(24);
  for (int i = 0; i < 24; ++i) one_each[i] = i;
  const auto loo = rf::grouped_jackknife(one_each, 24, stat, 3);
  EXPECT_NEAR(rf::jackknife_standard_error(loo), std::sqrt(ss / 23.0 / 24.0), 1e-12);

  std::vector<int> in_fours(24);
  std::vector<double> group_mean(6, 0.0);
  for (int i = 0; i < 24; ++i) {
    in_fours[i] = (i * 7) % 6;  // groups need not be contiguous
    group_mean[in_fours[i]] += v[i] / 4.0;
  }
  double gm = 0.0, gss = 0.0;
  for (double g : group_mean) gm += g / 6.0;
  for (double g : group_mean) gss += (g - gm) * (g - gm);
  const auto grouped = rf::grouped_jackknife(in_fours, 6, stat, 2);
  EXPECT_NEAR(rf::jackknife_standard_error(grouped), std::sqrt(gss / 5.0 / 6.0), 1e-12);
}

TEST(Jackknife, BitIdenticalForAnyThreadCountAndNaNForFailures) {
  const auto v = replica_values(40, 5);
  std::vector<int> g(40);
  for (int i = 0; i < 40; ++i) g[i] = i % 10;
  const auto one = rf::grouped_jackknife(g, 10, weighted_mean(v), 1);
  const auto four = rf::grouped_jackknife(g, 10, weighted_mean(v), 4);
  ASSERT_EQ(one.size(), 10u);
  for (std::size_t k = 0; k < one.size(); ++k) EXPECT_TRUE(same_bits(one[k], four[k])) << k;

  const rf::ReplicaStatistic fails_without_unit_3 = [](std::span<const int> m) {
    if (m[3] == 0) throw std::runtime_error("no fit");
    return 1.0;
  };
  const auto f = rf::grouped_jackknife(g, 10, fails_without_unit_3, 2);
  for (std::size_t k = 0; k < f.size(); ++k) EXPECT_EQ(std::isnan(f[k]), k == 3) << k;

  const std::atomic<bool> stopped{true};
  for (double x : rf::grouped_jackknife(g, 10, weighted_mean(v), 2, &stopped))
    EXPECT_TRUE(std::isnan(x));
}
