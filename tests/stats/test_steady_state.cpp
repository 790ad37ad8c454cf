#include "stats/steady_state.hpp"

#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "format/value_error.hpp"
#include "tests/stats/ar1.hpp"

namespace roughgas::stats {
namespace {

using testing::ar1;

constexpr double kPhi = 0.9;
const double kSigmaX = 1.0 / std::sqrt(1.0 - kPhi * kPhi);  // ≈ 2.29

std::vector<double> with_transient(std::vector<double> x, double amplitude, double decay) {
  for (std::size_t i = 0; i < x.size(); ++i)
    x[i] += amplitude * std::exp(-static_cast<double>(i) / decay);
  return x;
}
std::vector<double> with_ramp(std::vector<double> x, double total) {
  const double n = static_cast<double>(x.size());
  for (std::size_t i = 0; i < x.size(); ++i) x[i] += total * static_cast<double>(i) / n;
  return x;
}

// The detail quotes the drift by the one value(error) formatter (PDG rule).
TEST(SteadyState, DetailQuotesTheDriftByThePdgRule) {
  std::vector<double> x;
  for (int i = 0; i < 512; ++i) x.push_back(10.0 + std::sin(0.7 * i) + 0.001 * i);
  const auto c = check_steady_state(x, "T");
  const std::string drift = format::pdg_text(100.0 * c.drift / std::abs(c.mean),
                                             100.0 * c.drift_error / std::abs(c.mean)) +
                            "% of mean";
  EXPECT_NE(c.detail.find("T drift between halves " + drift), std::string::npos) << c.detail;
}

// 400 stationary series, τ = 19, 4096 samples (≈ 215 τ): the false-alarm rate of the
// combined (halves and trend) test is ≈ 0.5-1 %. Fixed seeds: deterministic.
TEST(SteadyState, StationaryAr1Passes) {
  int failures = 0;
  double err_ratio = 0.0;
  const int seeds = 400;
  for (int s = 0; s < seeds; ++s) {
    const SteadyStateCheck c = check_steady_state(ar1(4096, kPhi, 5000 + s, 10.0), "T_rot");
    failures += !c.reached;
    if (s == 0) {
      EXPECT_TRUE(c.reached) << c.detail;
      EXPECT_NE(c.detail.find("T_rot drift between halves"), std::string::npos) << c.detail;
      EXPECT_NE(c.detail.find("% of mean: within"), std::string::npos) << c.detail;
      EXPECT_NEAR(c.mean, 10.0, 1.0);
    }
    err_ratio += c.drift_error / (std::sqrt(2.0) * testing::ar1_exact_se(2048, kPhi));
  }
  // On average the error matches the exact one (each single one has ~8-16 blocks behind it).
  EXPECT_NEAR(err_ratio / seeds, 1.0, 0.1);
  std::cout << "stationary false alarms: " << failures << " / " << seeds << "\n";
  EXPECT_LE(failures, seeds / 100 + 2);
}

// Transient 3σ_x · exp(−t/800): the first half's mean is raised by ≈ 2.7, ≈ 9 exact drift
// errors (0.31), so it must fail even with the Student-t threshold at few blocks (≈ 4.5).
TEST(SteadyState, UncutTransientFails) {
  for (std::uint64_t s : {1, 2, 3, 4, 5}) {
    const auto x = with_transient(ar1(4096, kPhi, s, 10.0), 3.0 * kSigmaX, 800.0);
    const SteadyStateCheck c = check_steady_state(x, "T_rot");
    EXPECT_FALSE(c.reached) << c.detail;  // the trend, the halves or both
    EXPECT_LT(c.drift, 0.0);
    EXPECT_LT(c.trend, 0.0);
    EXPECT_NE(c.detail.find("beyond"), std::string::npos) << c.detail;
  }
}

// Ramp of 2σ_x over the span: trend ≈ 4.6 against an exact trend error ≈ 0.54.
TEST(SteadyState, LinearGrowthFails) {
  for (std::uint64_t s : {1, 2, 3, 4, 5}) {
    const auto x = with_ramp(ar1(4096, kPhi, 100 + s, 10.0), 2.0 * kSigmaX);
    const SteadyStateCheck c = check_steady_state(x, "T_tr");
    EXPECT_FALSE(c.reached) << c.detail;
    EXPECT_FALSE(c.trend_ok) << c.detail;
    EXPECT_GT(c.trend, 0.0);
  }
}

TEST(SteadyState, ConstantAndShortSeries) {
  const std::vector<double> flat(64, 1.5);
  EXPECT_TRUE(check_steady_state(flat, "R").reached);
  const std::vector<double> few{1.0, 2.0};
  const SteadyStateCheck c = check_steady_state(few, "R");
  EXPECT_FALSE(c.reached);
  EXPECT_FALSE(c.detail.empty());
}

std::vector<std::vector<double>> replicas(std::size_t r, std::size_t n, std::uint64_t seed,
                                          double amplitude = 0.0, double decay = 1.0,
                                          double ramp = 0.0) {
  std::vector<std::vector<double>> v;
  for (std::size_t k = 0; k < r; ++k) {
    auto x = with_transient(ar1(n, kPhi, seed * 1000 + k, 10.0), amplitude, decay);
    v.push_back(with_ramp(std::move(x), ramp));
  }
  return v;
}

// Ensemble verdict at the runner's scale (16 replicas × 400 samples, ~20 τ each: too short
// for a trustworthy per-replica blocking error). Per-replica 3σ tests would fail in some
// replica by chance; the pooled test (Student t, 15 dof) keeps the nominal 0.27 % per test.
TEST(SteadyState, PooledStationaryPasses) {
  int failures = 0, any_replica_failed = 0;
  const int seeds = 300;
  for (int s = 1; s <= seeds; ++s) {
    const auto v = replicas(16, 400, static_cast<std::uint64_t>(s));
    const SteadyStateCheck c = pooled_steady_state(std::span(v), "T_rot");
    failures += !c.reached;
    bool any = false;
    for (const auto& x : v) any = any || !check_steady_state(x, "T_rot").reached;
    any_replica_failed += any;
    if (s == 1) {
      EXPECT_NE(c.detail.find("spread of 16 replicas"), std::string::npos) << c.detail;
    }
  }
  std::cout << "pooled false alarms: " << failures << " / " << seeds
            << "; some replica failed its own test: " << any_replica_failed << "\n";
  EXPECT_LE(failures, seeds / 100 + 2);
  EXPECT_GT(any_replica_failed, 3 * failures);
}

// Replicas kicked at the same instants: each period is a sawtooth (a jump, then a linear
// decay of 20 times the noise's SD) on top of AR(1) noise, 10 whole periods of 20 samples. The raw
// series' least-squares slope leans with the sawtooth in every replica alike and fails; the means
// over whole periods are stationary and pass, and a ramp on top of the sawtooth is still seen.
TEST(SteadyState, CycleMeansAreImmuneToTheSawtoothAndStillSeeADrift) {
  const std::size_t m = 20, periods = 10;
  auto saw = replicas(16, m * periods, 11);
  for (auto& x : saw)
    for (std::size_t i = 0; i < x.size(); ++i)
      x[i] += 20.0 * kSigmaX * (0.5 - static_cast<double>(i % m) / (m - 1.0));
  EXPECT_FALSE(pooled_steady_state(std::span(saw), "T_rot").reached);
  std::vector<std::vector<double>> means, ramped;
  for (const auto& x : saw) {
    means.push_back(cycle_means(x, m));
    ramped.push_back(cycle_means(with_ramp(x, 6.0 * kSigmaX), m));
  }
  ASSERT_EQ(means.front().size(), periods);
  EXPECT_TRUE(pooled_steady_state(std::span(means), "T_rot").reached);
  EXPECT_FALSE(pooled_steady_state(std::span(ramped), "T_rot").reached);
  // An incomplete last period is dropped; one sample per period is the series itself.
  const std::vector<double> x{1, 2, 3, 4, 5, 6, 7};
  EXPECT_EQ(cycle_means(x, 3), (std::vector<double>{2, 5}));
  EXPECT_EQ(cycle_means(x, 1), x);
}

TEST(SteadyState, PooledDetectsTransientAndGrowth) {
  for (std::uint64_t s : {1, 2, 3}) {
    const auto tr = replicas(16, 400, 70 + s, 2.0 * kSigmaX, 50.0);
    const SteadyStateCheck a = pooled_steady_state(std::span(tr), "T_rot");
    EXPECT_FALSE(a.reached) << a.detail;
    const auto gr = replicas(16, 400, 80 + s, 0.0, 1.0, 3.0);
    const SteadyStateCheck b = pooled_steady_state(std::span(gr), "T_rot");
    EXPECT_FALSE(b.reached) << b.detail;
  }
}

TEST(SteadyState, PooledFromSummariesMatchesSeries) {
  const auto v = replicas(8, 300, 9);
  std::vector<HalvesSummary> s;
  for (const auto& x : v) s.push_back(summarize_halves(x));
  const SteadyStateCheck a = pooled_steady_state(std::span<const HalvesSummary>(s), "x");
  const SteadyStateCheck b = pooled_steady_state(std::span(v), "x");
  EXPECT_EQ(a.drift, b.drift);
  EXPECT_EQ(a.detail, b.detail);
  EXPECT_EQ(s[0].n, 300u);
  // One replica: no spread; the convenience overload falls back to blocking errors.
  const std::vector<std::vector<double>> one(v.begin(), v.begin() + 1);
  const SteadyStateCheck c = pooled_steady_state(std::span(one), "x");
  EXPECT_NE(c.detail.find("blocking the second half"), std::string::npos) << c.detail;
  const SteadyStateCheck d = pooled_steady_state(std::span<const HalvesSummary>(s).first(1), "x");
  EXPECT_FALSE(d.reached);
  EXPECT_NE(d.detail.find(">= 2 replicas"), std::string::npos) << d.detail;
}

}  // namespace
}  // namespace roughgas::stats

namespace roughgas::stats {
namespace {
using testing::ar1;

// With fewer than 4 replicas the replica spread cannot fail (2 replicas: a 3σ threshold of
// 235σ); each replica's own series decides. Two replicas that start far below their steady
// state (T = 0.5 against ~17, relaxing over the first ~3 % of the span) are not "reached".
TEST(SteadyStateVerdict, TwoReplicasWithATransientAreNotReached) {
  std::vector<std::vector<double>> series;
  for (std::uint64_t seed : {11u, 12u}) {
    auto x = ar1(200, 0.5, seed, 17.0);
    for (std::size_t i = 0; i < x.size(); ++i) x[i] -= 16.5 * std::exp(-double(i) / 3.0);
    series.push_back(x);
  }
  const auto c = pooled_steady_state(std::span<const std::vector<double>>(series), "T_tr");
  EXPECT_EQ(verdict_of(c), Verdict::not_reached) << c.detail;
  // The old pooled test on the same data could not fail.
  std::vector<HalvesSummary> h;
  for (const auto& x : series) h.push_back(summarize_halves(x));
  EXPECT_TRUE(pooled_steady_state(std::span<const HalvesSummary>(h), "T_tr").reached);
}

TEST(SteadyStateVerdict, FewReplicasStationaryAreReachedAndShortOnesInconclusive) {
  std::vector<std::vector<double>> series = {ar1(400, 0.5, 21, 17.0), ar1(400, 0.5, 22, 17.0)};
  auto c = pooled_steady_state(std::span<const std::vector<double>>(series), "T_tr");
  EXPECT_EQ(verdict_of(c), Verdict::reached) << c.detail;
  series = {ar1(12, 0.5, 23, 17.0), ar1(12, 0.5, 24, 17.0)};
  c = pooled_steady_state(std::span<const std::vector<double>>(series), "T_tr");
  EXPECT_EQ(verdict_of(c), Verdict::inconclusive) << c.detail;
  EXPECT_FALSE(c.reached);
  EXPECT_STREQ(verdict_text(Verdict::inconclusive), "inconclusive");
}

TEST(SteadyStateVerdict, FourReplicasOrMoreArePooled) {
  std::vector<std::vector<double>> series;
  for (std::uint64_t seed = 31; seed < 35; ++seed) series.push_back(ar1(400, 0.5, seed, 17.0));
  const auto c = pooled_steady_state(std::span<const std::vector<double>>(series), "T_tr");
  EXPECT_TRUE(c.conclusive);
  EXPECT_NE(c.detail.find("spread of 4 replicas"), std::string::npos) << c.detail;
}

}  // namespace
}  // namespace roughgas::stats
