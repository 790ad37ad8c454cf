#include "stats/blocking.hpp"

#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "stats/moments.hpp"
#include "tests/stats/ar1.hpp"

namespace roughgas::stats {
namespace {

using testing::ar1;
using testing::ar1_exact_se;

constexpr double kPhi = 0.9;
constexpr double kTau = (1.0 + kPhi) / (1.0 - kPhi);  // 19 in the τ = 1 + 2Σρ convention

TEST(Blocking, Ar1ExactSeFormula) {
  // Asymptotically SE² = σ²_x (1+φ)/(1−φ)/n with σ²_x = 1/(1−φ²).
  const std::size_t n = 1 << 17;
  const double asym = std::sqrt(1.0 / (1.0 - kPhi * kPhi) * kTau / static_cast<double>(n));
  EXPECT_NEAR(ar1_exact_se(n, kPhi) / asym, 1.0, 1e-3);
  EXPECT_NEAR(ar1_exact_se(2, 0.0), std::sqrt(0.5), 1e-15);
}

// At N = 2^17 the criterion picks block size 512 (256 blocks): se is uncertain by ~4.4 %, so
// 15 % is > 3σ for every seed.
TEST(Blocking, Ar1StandardErrorMatchesExact) {
  const std::size_t n = 1 << 17;
  const double exact = ar1_exact_se(n, kPhi);
  for (std::uint64_t seed : {1, 2, 3, 4, 5, 6, 7, 8}) {
    const auto x = ar1(n, kPhi, seed);
    const BlockingResult r = blocking_analysis(x);
    EXPECT_TRUE(r.reliable) << r.note;
    EXPECT_GE(r.blocks, 100u) << r.note;
    EXPECT_NEAR(r.se / exact, 1.0, 0.15) << "seed " << seed << ": " << r.note;
    // The iid error is too small by ≈ √τ = √19 ≈ 4.36.
    EXPECT_NEAR(r.se / r.naive_se, std::sqrt(kTau), 0.15 * std::sqrt(kTau)) << "seed " << seed;
    EXPECT_LT(r.naive_se, exact / 3.5);
    EXPECT_EQ(r.levels.front().se, r.naive_se);
    EXPECT_DOUBLE_EQ(r.tau_int, (r.se / r.naive_se) * (r.se / r.naive_se));
  }
}

// τ_int ∝ se², so its noise is twice se's: at N = 2^20 (1024 blocks) it is ~4.5 %, and
// 20 % is > 4σ.
TEST(Blocking, Ar1TauMatchesTheory) {
  const std::size_t n = 1 << 20;
  for (std::uint64_t seed : {11, 12, 13, 14}) {
    const BlockingResult r = blocking_analysis(ar1(n, kPhi, seed));
    EXPECT_TRUE(r.reliable) << r.note;
    EXPECT_NEAR(r.tau_int / kTau, 1.0, 0.20) << "seed " << seed << ": " << r.note;
    EXPECT_NEAR(r.se / ar1_exact_se(n, kPhi), 1.0, 0.10) << "seed " << seed;
  }
}

TEST(Blocking, IidSeriesHasTauOne) {
  std::mt19937_64 rng(5);
  std::normal_distribution<double> g(3.0, 2.0);
  std::vector<double> x(1 << 16);
  for (auto& v : x) v = g(rng);
  const BlockingResult r = blocking_analysis(x);
  EXPECT_TRUE(r.reliable) << r.note;
  EXPECT_NEAR(r.tau_int, 1.0, 0.15) << r.note;
  EXPECT_NEAR(r.se, 2.0 / std::sqrt(static_cast<double>(x.size())), 0.15 * r.se);
  EXPECT_NEAR(r.mean, 3.0, 5 * r.se);
}

// Blocking works with deviations, so a large offset changes nothing but the mean.
TEST(Blocking, LargeOffset) {
  const auto x0 = ar1(1 << 15, kPhi, 21);
  const auto x1 = ar1(1 << 15, kPhi, 21, 1e8);
  const BlockingResult r0 = blocking_analysis(x0), r1 = blocking_analysis(x1);
  EXPECT_EQ(r0.level, r1.level);
  EXPECT_NEAR(r1.se / r0.se, 1.0, 1e-5);
  EXPECT_NEAR(r1.mean - 1e8, r0.mean, 1e-6);
}

TEST(Blocking, ShortSeriesIsFlagged) {
  // τ = 199 with 2000 samples: N = 10 τ < 50 τ.
  const BlockingResult r = blocking_analysis(ar1(2000, 0.99, 4));
  EXPECT_FALSE(r.reliable);
  EXPECT_FALSE(r.note.empty());
  EXPECT_GT(r.se, r.naive_se);
}

TEST(Blocking, Levels) {
  std::vector<double> x(37);
  for (std::size_t i = 0; i < x.size(); ++i) x[i] = static_cast<double>(i % 5);
  const auto lv = blocking_levels(x);
  ASSERT_EQ(lv.size(), 5u);  // 37, 18, 9, 4, 2 blocks
  const std::size_t blocks[] = {37, 18, 9, 4, 2};
  for (std::size_t k = 0; k < lv.size(); ++k) {
    EXPECT_EQ(lv[k].level, static_cast<int>(k));
    EXPECT_EQ(lv[k].block_size, std::size_t{1} << k);
    EXPECT_EQ(lv[k].blocks, blocks[k]);
    EXPECT_NEAR(lv[k].se_error, lv[k].se / std::sqrt(2.0 * (blocks[k] - 1.0)), 1e-15);
  }
  Moments m;
  for (double v : x) m.add(v);
  EXPECT_DOUBLE_EQ(lv[0].se, m.standard_error());
}

TEST(Blocking, EdgeCases) {
  const BlockingResult e = blocking_analysis({});
  EXPECT_FALSE(e.reliable);
  EXPECT_EQ(e.se, 0.0);
  const std::vector<double> one{4.0};
  const BlockingResult o = blocking_analysis(one);
  EXPECT_FALSE(o.reliable);
  EXPECT_EQ(o.mean, 4.0);
  EXPECT_EQ(o.se, 0.0);
  const std::vector<double> c(100, 2.5);
  const BlockingResult k = blocking_analysis(c);
  EXPECT_TRUE(k.reliable);
  EXPECT_EQ(k.se, 0.0);
  EXPECT_EQ(k.tau_int, 1.0);
  std::vector<double> bad(100, 1.0);
  bad[50] = std::numeric_limits<double>::quiet_NaN();
  const BlockingResult b = blocking_analysis(bad);
  EXPECT_FALSE(b.reliable);
  EXPECT_FALSE(b.note.empty());
  // Too short to reach min_blocks at any level > 0: falls back, flagged.
  const std::vector<double> few{1, 2, 3, 4, 5};
  const BlockingResult f = blocking_analysis(few);
  EXPECT_FALSE(f.reliable);
  EXPECT_EQ(f.level, 0);
}

// Independent replicas: the SD of replica means / √R is the right error (docs/statistics.md).
TEST(ReplicaMeanSe, Ar1Replicas) {
  const std::size_t len = 1024, reps = 256;  // se uncertain by 1/√510 ≈ 4.4 %
  const double exact = ar1_exact_se(len, kPhi) / std::sqrt(static_cast<double>(reps));
  std::vector<double> means;
  double naive2 = 0.0;
  for (std::size_t k = 0; k < reps; ++k) {
    Moments m;
    for (double v : ar1(len, kPhi, 1000 + k)) m.add(v);
    means.push_back(m.mean());
    naive2 += m.variance();
  }
  const ReplicaMeanSE r = replica_mean_se(means);
  ASSERT_TRUE(r.available) << r.note;
  EXPECT_EQ(r.replicas, reps);
  EXPECT_NEAR(r.se / exact, 1.0, 0.15);
  // Pooling the samples as if independent is ≈ √τ too small.
  const double pooled_naive = std::sqrt(naive2 / reps / static_cast<double>(len * reps));
  EXPECT_NEAR(r.se / pooled_naive, std::sqrt(kTau), 0.2 * std::sqrt(kTau));
  EXPECT_GT(r.se / pooled_naive, 3.5);
}

TEST(ReplicaMeanSe, Unavailable) {
  const ReplicaMeanSE z = replica_mean_se({});
  EXPECT_FALSE(z.available);
  EXPECT_EQ(z.se, 0.0);
  EXPECT_EQ(z.mean, 0.0);
  const std::vector<double> one{3.0};
  const ReplicaMeanSE o = replica_mean_se(one);
  EXPECT_FALSE(o.available);
  EXPECT_EQ(o.se, 0.0);
  EXPECT_EQ(o.mean, 3.0);
  EXPECT_FALSE(o.note.empty());
  const std::vector<double> two{1.0, 3.0};
  const ReplicaMeanSE t = replica_mean_se(two);
  EXPECT_TRUE(t.available);
  EXPECT_DOUBLE_EQ(t.se, 1.0);
  const std::vector<double> nan{1.0, std::nan("")};
  const ReplicaMeanSE n = replica_mean_se(nan);
  EXPECT_FALSE(n.available);
  EXPECT_FALSE(std::isnan(n.se));
  EXPECT_FALSE(std::isnan(n.mean));
}

}  // namespace
}  // namespace roughgas::stats
