#include "stats/moments.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include <gtest/gtest.h>

namespace roughgas::stats {
namespace {

Moments stream(const std::vector<double>& x, std::size_t b = 0, std::size_t e = SIZE_MAX) {
  Moments m;
  for (std::size_t i = b; i < std::min(e, x.size()); ++i) m.add(x[i]);
  return m;
}

// Reference central moments: two passes in long double.
struct Ref {
  long double mean = 0, m2 = 0, m3 = 0, m4 = 0, m5 = 0, m6 = 0;
};
Ref two_pass(const std::vector<double>& x) {
  Ref r;
  for (double v : x) r.mean += v;
  r.mean /= static_cast<long double>(x.size());
  for (double v : x) {
    const long double d = v - r.mean;
    r.m2 += d * d;
    r.m3 += d * d * d;
    r.m4 += d * d * d * d;
    r.m5 += d * d * d * d * d;
    r.m6 += d * d * d * d * d * d;
  }
  return r;
}

double rel(double a, double b) {
  return std::abs(a - b) / std::abs(b);
}

// Skewed data (exponential, skewness 2) far from zero, as energies and temperatures are.
std::vector<double> shifted_exponential(std::size_t n, double offset, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::exponential_distribution<double> e(1.0);
  std::vector<double> x(n);
  for (auto& v : x) v = offset + e(rng);
  return x;
}

TEST(Moments, ExactSmallData) {
  Moments m = stream({1, 2, 3, 4, 5});
  EXPECT_EQ(m.count(), 5u);
  EXPECT_DOUBLE_EQ(m.mean(), 3.0);
  EXPECT_DOUBLE_EQ(m.m2(), 10.0);
  EXPECT_NEAR(m.m3(), 0.0, 1e-12);
  EXPECT_DOUBLE_EQ(m.m4(), 34.0);
  EXPECT_DOUBLE_EQ(m.variance(), 2.5);
  EXPECT_DOUBLE_EQ(m.population_variance(), 2.0);
  EXPECT_DOUBLE_EQ(m.standard_error(), std::sqrt(0.5));
  EXPECT_DOUBLE_EQ(m.kurtosis(), 1.7);
  EXPECT_NEAR(m.m5(), 0.0, 1e-12);
  EXPECT_DOUBLE_EQ(m.m6(), 130.0);  // 2 (2^6 + 1)
  EXPECT_DOUBLE_EQ(m.standardized_sixth(), 25.0 * 130.0 / 1000.0);

  Moments s = stream({0, 0, 0, 1});
  EXPECT_DOUBLE_EQ(s.mean(), 0.25);
  EXPECT_DOUBLE_EQ(s.m2(), 0.75);
  EXPECT_DOUBLE_EQ(s.m3(), 0.375);
  EXPECT_DOUBLE_EQ(s.m4(), 0.328125);
  // Deviations -1/4 (three times) and 3/4.
  EXPECT_DOUBLE_EQ(s.m5(), 3 * std::pow(-0.25, 5) + std::pow(0.75, 5));
  EXPECT_DOUBLE_EQ(s.m6(), 3 * std::pow(0.25, 6) + std::pow(0.75, 6));
  EXPECT_NEAR(s.skewness(), 2.0 * 0.375 / std::pow(0.75, 1.5), 1e-14);
  EXPECT_NEAR(s.kurtosis(), 4.0 * 0.328125 / (0.75 * 0.75), 1e-14);
  EXPECT_NEAR(s.excess_kurtosis(), s.kurtosis() - 3.0, 1e-15);
}

TEST(Moments, UndefinedIsNaN) {
  Moments m;
  EXPECT_TRUE(std::isnan(m.mean()));
  EXPECT_TRUE(std::isnan(m.variance()));
  m.add(7.0);
  EXPECT_EQ(m.mean(), 7.0);
  EXPECT_TRUE(std::isnan(m.variance()));
  EXPECT_TRUE(std::isnan(m.standard_error()));
  EXPECT_EQ(m.population_variance(), 0.0);
  m.add(7.0);
  EXPECT_EQ(m.variance(), 0.0);
  EXPECT_TRUE(std::isnan(m.skewness()));  // zero variance
  EXPECT_TRUE(std::isnan(m.kurtosis()));
}

TEST(Moments, KnownDistributions) {
  std::mt19937_64 rng(20240601);
  std::normal_distribution<double> g(0.0, 1.0);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::exponential_distribution<double> e(1.0);
  Moments mg, mu, me;
  const int n = 1'000'000;
  for (int i = 0; i < n; ++i) {
    mg.add(1e4 + g(rng));  // Boost.Accumulators gives excess kurtosis ~4031 here
    mu.add(u(rng));
    me.add(e(rng));
  }
  // Tolerances are >= 4 standard errors of the sample statistics at n = 1e6.
  EXPECT_NEAR(mg.mean(), 1e4, 5e-3);
  EXPECT_NEAR(mg.variance(), 1.0, 6e-3);
  EXPECT_NEAR(mg.skewness(), 0.0, 0.01);
  EXPECT_NEAR(mg.kurtosis(), 3.0, 0.02);
  EXPECT_NEAR(mg.standardized_sixth(), 15.0, 0.4);  // SE of mu6 ~ 0.07 at n = 1e6
  EXPECT_NEAR(mu.variance(), 1.0 / 12.0, 5e-4);
  EXPECT_NEAR(mu.skewness(), 0.0, 0.005);
  EXPECT_NEAR(mu.kurtosis(), 1.8, 0.005);
  EXPECT_NEAR(me.skewness(), 2.0, 0.1);
  EXPECT_NEAR(me.kurtosis(), 9.0, 1.0);
}

TEST(Moments, MergeEqualsStreamingAtLargeOffset) {
  for (double offset : {0.0, 1e8}) {
    const auto x = shifted_exponential(20'000, offset, 7);
    const Ref ref = two_pass(x);
    const Moments all = stream(x);
    Moments a = stream(x, 0, 6'000);
    a.merge(stream(x, 6'000));
    for (const Moments* m : std::vector<const Moments*>{&all, &a}) {
      EXPECT_EQ(m->count(), x.size());
      EXPECT_LT(rel(m->mean(), static_cast<double>(ref.mean)), 1e-14);
      EXPECT_LT(rel(m->m2(), static_cast<double>(ref.m2)), 1e-9) << "offset " << offset;
      EXPECT_LT(rel(m->m3(), static_cast<double>(ref.m3)), 1e-9) << "offset " << offset;
      EXPECT_LT(rel(m->m4(), static_cast<double>(ref.m4)), 1e-9) << "offset " << offset;
      EXPECT_LT(rel(m->m5(), static_cast<double>(ref.m5)), 1e-9) << "offset " << offset;
      EXPECT_LT(rel(m->m6(), static_cast<double>(ref.m6)), 1e-9) << "offset " << offset;
    }
    EXPECT_LT(rel(a.m5(), all.m5()), 1e-9);
    EXPECT_LT(rel(a.m6(), all.m6()), 1e-9);
    EXPECT_LT(rel(a.m2(), all.m2()), 1e-9);
    EXPECT_LT(rel(a.m3(), all.m3()), 1e-9);
    EXPECT_LT(rel(a.m4(), all.m4()), 1e-9);
    EXPECT_NEAR(a.skewness(), all.skewness(), 1e-9);
    EXPECT_NEAR(a.kurtosis(), all.kurtosis(), 1e-8);
  }
}

// Why the class keeps central moments: sums of raw powers cancel catastrophically at 1e8.
TEST(Moments, RawPowerSumsFailAtLargeOffset) {
  const auto x = shifted_exponential(20'000, 1e8, 7);
  const Ref ref = two_pass(x);
  double s1 = 0, s2 = 0, s3 = 0, s4 = 0;
  for (double v : x) {
    s1 += v;
    s2 += v * v;
    s3 += v * v * v;
    s4 += v * v * v * v;
  }
  const double n = static_cast<double>(x.size());
  const double mu = s1 / n;
  const double m2_raw = s2 - n * mu * mu;
  const double m4_raw = s4 - 4 * mu * s3 + 6 * mu * mu * s2 - 3 * n * mu * mu * mu * mu;
  const double var_raw = m2_raw / (n - 1);
  const double kurt_raw = n * m4_raw / (m2_raw * m2_raw);
  const double true_var = static_cast<double>(ref.m2) / (n - 1);
  // Each raw sum is ~1e20 (s2) with an ulp ~1e4, the size of M2 itself.
  EXPECT_GT(rel(var_raw, true_var), 1e-2) << var_raw << " vs " << true_var;
  EXPECT_FALSE(std::abs(kurt_raw - 9.0) < 1.0) << kurt_raw;
  EXPECT_LT(rel(stream(x).variance(), true_var), 1e-9);
}

TEST(Moments, ManyWayMergeInFixedOrder) {
  const auto x = shifted_exponential(50'000, 1e8, 11);
  const Moments all = stream(x);
  // 16 "replicas" of uneven sizes, one empty.
  std::vector<std::size_t> cuts{0};
  std::mt19937_64 rng(3);
  for (int k = 0; k < 15; ++k)
    cuts.push_back(std::uniform_int_distribution<std::size_t>(0, x.size())(rng));
  cuts.push_back(x.size());
  std::sort(cuts.begin(), cuts.end());
  cuts.insert(cuts.begin() + 5, cuts[5]);  // an empty part
  auto merged = [&] {
    Moments m;
    for (std::size_t k = 0; k + 1 < cuts.size(); ++k) m.merge(stream(x, cuts[k], cuts[k + 1]));
    return m;
  };
  const Moments m1 = merged();
  EXPECT_EQ(m1.count(), all.count());
  EXPECT_LT(rel(m1.mean(), all.mean()), 1e-14);
  EXPECT_LT(rel(m1.m2(), all.m2()), 1e-9);
  EXPECT_LT(rel(m1.m3(), all.m3()), 1e-9);
  EXPECT_LT(rel(m1.m4(), all.m4()), 1e-9);
  EXPECT_LT(rel(m1.m5(), all.m5()), 1e-9);
  EXPECT_LT(rel(m1.m6(), all.m6()), 1e-9);
  // Same order, same bits: reproducible ensemble output.
  EXPECT_EQ(merged(), m1);
  // Merging into / with an empty set is the identity.
  Moments e;
  e.merge(m1);
  EXPECT_EQ(e, m1);
  Moments c = m1;
  c.merge(Moments{});
  EXPECT_EQ(c, m1);
}

TEST(Moments, ArrayRoundTrip) {
  const Moments m = stream(shifted_exponential(1000, 5.0, 1));
  const auto a = m.to_array();
  EXPECT_EQ(a[0], 1000.0);
  EXPECT_EQ(Moments::from_array(a), m);
  EXPECT_THROW(Moments::from_array({-1, 0, 0, 0, 0, 0, 0, 0}), std::invalid_argument);
  EXPECT_THROW(Moments::from_array({1.5, 0, 0, 0, 0, 0, 0, 0}), std::invalid_argument);
  EXPECT_THROW(Moments::from_array({std::nan(""), 0, 0, 0, 0, 0, 0, 0}), std::invalid_argument);
}

// A checkpointed and restored accumulator continues bit-identically.
TEST(Moments, CheckpointRestartIsExact) {
  const auto x = shifted_exponential(2000, 1e8, 13);
  const Moments all = stream(x);
  Moments restored = Moments::from_array(stream(x, 0, 777).to_array());
  for (std::size_t i = 777; i < x.size(); ++i) restored.add(x[i]);
  EXPECT_EQ(restored, all);
}

}  // namespace
}  // namespace roughgas::stats
