// The kurtoses free of the finite-N bias of per-snapshot scaling (docs/statistics.md): the
// exact factor for Gaussian components, checked by Monte Carlo, and an elastic gas, whose
// velocities are uniform on the energy-momentum shell, at small N.
#include <gsl/gsl_randist.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include "analysis/distribution_fits.hpp"
#include "analysis/summarize.hpp"
#include "ensemble/ensemble.hpp"
#include "scene/parser.hpp"
#include "stats/histogram.hpp"
#include "stats/moments.hpp"
#include "tests/fitting/synth.hpp"

namespace {

using namespace roughgas;
namespace ft = roughgas::fitting::test;

// Snapshots of N particles with d Gaussian components, scaled as ReplicaRun::take_snapshot
// scales them (each component about its own mean, σ pooled over the components), pooled
// into one Moments; also the SE of the pooled kurtosis from the spread over snapshots.
struct Pooled {
  double K = 0, se = 0;
};
Pooled snapshot_scaled_gaussian(gsl_rng* rng, int N, int d, int snapshots) {
  stats::Moments pooled, per_snapshot;
  std::vector<double> x(static_cast<std::size_t>(N * d));
  for (int s = 0; s < snapshots; ++s) {
    for (auto& v : x) v = gsl_ran_gaussian(rng, 1.0);
    double s2 = 0;
    for (int c = 0; c < d; ++c) {
      double m = 0;
      for (int i = 0; i < N; ++i) m += x[i * d + c];
      m /= N;
      for (int i = 0; i < N; ++i) x[i * d + c] -= m, s2 += x[i * d + c] * x[i * d + c];
    }
    const double sigma = std::sqrt(s2 / (N * d));
    stats::Moments one;
    for (double v : x) one.add(v / sigma), pooled.add(v / sigma);
    per_snapshot.add(one.kurtosis());
  }
  return {pooled.kurtosis(), per_snapshot.stddev() / std::sqrt(snapshots)};
}

// Law: for Gaussian components scaled per snapshot, E[K] = 3k/(k+2) with k = d(N-1), so
// K times finite_n_kurtosis_factor(N, d) is 3; the uncorrected K is not (at N = 8 the bias is
// 10 to 20 standard errors).
TEST(KurtosisBias, SnapshotScaledGaussianKurtosisIsLowByExactlyThreeKOverKPlusTwo) {
  auto rng = ft::make_rng(2024, 0);
  for (const int d : {1, 2}) {
    for (const int N : {8, 64}) {
      const auto p = snapshot_scaled_gaussian(rng.get(), N, d, 200000 / N);
      const double k = d * (N - 1.0);
      EXPECT_NEAR(p.K, 3.0 * k / (k + 2.0), 3 * p.se) << "N = " << N << ", d = " << d;
      const double c = analysis::finite_n_kurtosis_factor(N, d);
      EXPECT_NEAR(c, (k + 2.0) / k, 1e-15);
      EXPECT_NEAR(c * p.K, 3.0, 3 * c * p.se) << "N = " << N << ", d = " << d;
      if (N == 8) {
        EXPECT_GT(3.0 - p.K, 8 * p.se) << "the bias must be visible at N = 8";
      }
    }
  }
  EXPECT_EQ(analysis::finite_n_kurtosis_factor(1, 2), 1.0);
}

// Law (delta method): for a non-Gaussian symmetric distribution the bias is not the Gaussian
// factor's; removing (6 - 2K)/N + (3K² - K - 2μ6)/(dN) gives the true kurtosis. Generalized
// normal α = 1.5 (K = 3.762) at N = 256, d = 2: the Gaussian factor leaves it ~0.02 low.
TEST(KurtosisBias, NonGaussianKurtosisIsUnbiasedToOrderOneOverN) {
  auto rng = ft::make_rng(2025, 1);
  const int N = 256, d = 2, snapshots = 16000;
  const double alpha = 1.5, K_true = fitting::gennorm_kurtosis(alpha);
  stats::Moments pooled, per_snapshot;
  stats::Histogram h(-8.0, 8.0, 200);
  std::vector<double> x(static_cast<std::size_t>(N * d));
  for (int s = 0; s < snapshots; ++s) {
    x = ft::draw(rng.get(), alpha, x.size());
    double s2 = 0;
    for (int c = 0; c < d; ++c) {
      double m = 0;
      for (int i = 0; i < N; ++i) m += x[i * d + c];
      m /= N;
      for (int i = 0; i < N; ++i) x[i * d + c] -= m, s2 += x[i * d + c] * x[i * d + c];
    }
    const double sigma = std::sqrt(s2 / (N * d));
    stats::Moments one;
    for (double v : x) one.add(v / sigma), pooled.add(v / sigma), h.add(v / sigma);
    per_snapshot.add(one.kurtosis());
  }
  const double se = per_snapshot.stddev() / std::sqrt(snapshots);
  const double K = analysis::unbiased_snapshot_kurtosis(
      pooled.kurtosis(), analysis::standardized_sixth_moment(h), N, d);
  EXPECT_NEAR(K, K_true, 3 * se) << "raw " << pooled.kurtosis();
  const double gaussian = analysis::finite_n_kurtosis_factor(N, d) * pooled.kurtosis();
  EXPECT_GT(K_true - gaussian, 3 * se) << "the Gaussian factor alone must fall short here";
  std::printf(
      "generalized normal 1.5, N = 256: true K %.4f, raw %.4f, Gaussian factor %.4f, "
      "O(1/N) correction %.4f, SE %.4f\n",
      K_true, pooled.kurtosis(), gaussian, K, se);
}

// Law (delta method, sixth moment): the same per-snapshot scaling biases μ6 = ⟨x⁶⟩/⟨x²⟩³;
// removing (15K - 3μ6)/N + (6Kμ6 - 3μ6 - 3μ8)/(dN) gives the true μ6, and so the true third
// Sonine coefficient a3 = K - 2 - μ6/15. Generalized normal α = 1.5 (μ6 = 26.98, a3 = -0.036) and
// Gaussian snapshots (a3 = 0) at N = 256, spins (d = 1) and velocities (d = 2). (At N = 64 and
// α = 1.5 the O(1/N²) rest leaves μ6 about 3 % low.)
TEST(KurtosisBias, SixthMomentAndA3AreUnbiasedToOrderOneOverN) {
  auto rng = ft::make_rng(2026, 2);
  for (const double alpha : {2.0, 1.5}) {
    for (const int d : {1, 2}) {
      const int N = 256, snapshots = 4000000 / (N * d);
      const double g1 = std::tgamma(1 / alpha), g3 = std::tgamma(3 / alpha);
      const double K_true = fitting::gennorm_kurtosis(alpha);
      const double mu6_true = std::tgamma(7 / alpha) * g1 * g1 / (g3 * g3 * g3);
      stats::Moments pooled, per_mu6, per_a3_raw;
      stats::Histogram h(-10.0, 10.0, 400);
      std::vector<double> x(static_cast<std::size_t>(N * d));
      for (int s = 0; s < snapshots; ++s) {
        x = ft::draw(rng.get(), alpha, x.size());
        double s2 = 0;
        for (int c = 0; c < d; ++c) {
          double m = 0;
          for (int i = 0; i < N; ++i) m += x[i * d + c];
          m /= N;
          for (int i = 0; i < N; ++i) x[i * d + c] -= m, s2 += x[i * d + c] * x[i * d + c];
        }
        const double sigma = std::sqrt(s2 / (N * d));
        stats::Moments one;
        for (double v : x) one.add(v / sigma), pooled.add(v / sigma), h.add(v / sigma);
        per_mu6.add(one.standardized_sixth());
      }
      const double se = per_mu6.stddev() / std::sqrt(snapshots);
      const double raw6 = pooled.standardized_sixth();
      const double K = analysis::unbiased_snapshot_kurtosis(pooled.kurtosis(), raw6, N, d);
      const double mu6 =
          analysis::unbiased_snapshot_sixth(raw6, K, analysis::standardized_eighth_moment(h), N, d);
      const double a3_true = analysis::sonine_a3(K_true, mu6_true);
      std::printf(
          "alpha %.1f, d = %d, N = %d: mu6 true %.4f, raw %.4f, corrected %.4f (SE %.4f); "
          "a3 true %.5f, corrected %.5f, raw %.5f\n",
          alpha, d, N, mu6_true, raw6, mu6, se, a3_true, analysis::sonine_a3(K, mu6),
          analysis::sonine_a3(pooled.kurtosis(), raw6));
      EXPECT_NEAR(mu6, mu6_true, 3 * se) << "alpha " << alpha << ", d = " << d;
      EXPECT_GT(mu6_true - raw6, 3 * se) << "the bias must be visible";
    }
  }
  // Gaussian: a3 = 0 exactly (μ6 = 15, K = 3).
  EXPECT_DOUBLE_EQ(analysis::sonine_a3(3.0, 15.0), 0.0);
}

double run_raw_kurtosis(const std::vector<ReplicaResult>& results) {
  stats::Moments m;
  for (const auto& r : results) m.merge(r.v_scaled);
  return m.kurtosis();
}

// Law: an elastic gas of N hard disks has velocities uniform on the shell of fixed energy and
// zero momentum, the sphere of the snapshot-scaled Gaussian, so its corrected K_v is 3 at any
// N. At N = 64 the uncorrected value 3·63/64 = 2.953 lies many standard errors below.
TEST(KurtosisBias, ElasticGasGivesGaussianVelocityKurtosisAtSixtyFourDisks) {
  const Scene scene = parse_scene_string(R"(
[system]
N = 64
area_fraction = 0.1
[collision]
r = 1.0
r_t = -1.0
[run]
replicas = 8
seed = 3
equilibrate = 20
sample = 3000
samples = 3000
[observe]
histograms = ["v"]
snapshot = false
)");
  EnsembleOptions o;
  o.last = scene.run.replicas;
  o.threads = 2;
  const auto run = run_ensemble(scene, o);
  analysis::AnalysisOptions ao;
  ao.bootstrap_resamples = 200;
  ao.toys = 0;
  ao.threads = 2;
  const auto s = analysis::summarize(scene, run.results, ao);
  const auto* K = s.find("kurtosis_v");
  ASSERT_TRUE(K && K->error) << (K ? K->text : "no kurtosis_v");
  EXPECT_NEAR(K->value, 3.0, 2 * *K->error) << K->text;
  const double raw = run_raw_kurtosis(run.results);
  EXPECT_GT(3.0 - raw, 3 * *K->error) << "uncorrected " << raw << ", error " << *K->error;
  // a2 = K/3 - 1 with the kurtosis' error / 3.
  const auto* a2 = s.find("a2_v");
  ASSERT_TRUE(a2 && a2->error);
  EXPECT_NEAR(a2->value, K->value / 3 - 1, 1e-12);
  EXPECT_NEAR(*a2->error, *K->error / 3, 1e-12);
  EXPECT_NEAR(a2->value, 0.0, 2 * *a2->error);
  // a3 of the elastic gas is 0 as well (its μ6 is the sphere's).
  const auto* a3 = s.find("a3_v");
  ASSERT_TRUE(a3 && a3->error);
  EXPECT_NEAR(a3->value, 0.0, 2 * *a3->error) << a3->text;
  EXPECT_NE(a3->method.find("bootstrap over"), std::string::npos) << a3->method;
  RecordProperty("K_v", K->text);
  RecordProperty("K_v_uncorrected", std::to_string(raw));
  std::printf("elastic N = 64: K_v = %s (uncorrected %.4f), a2_v = %s, a3_v = %s\n",
              K->text.c_str(), raw, a2->text.c_str(), a3->text.c_str());
}

}  // namespace
