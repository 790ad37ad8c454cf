#include "fitting/gennorm_fit.hpp"
#include "fitting/work_context.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <vector>

#include <gsl/gsl_randist.h>
#include <gsl/gsl_rng.h>

#include "fitting/bootstrap.hpp"
#include "synth.hpp"

namespace rf = roughgas::fitting;
namespace rt = roughgas::fitting::test;

TEST(Gennorm, PaperParametersTestVectors) {
  // docs/statistics.md: alpha -> (A sigma, B) for the normalised distribution with variance
  // sigma^2.
  struct Row {
    double alpha, A, B;
  };
  for (const Row& row : {Row{2.0, 0.398942, 0.5}, Row{1.5, 0.475967, 0.796632},
                         Row{1.0, 0.707107, 1.414214}, Row{3.0, 0.342095, 0.228064}}) {
    EXPECT_NEAR(rf::gennorm_A(row.alpha), row.A, 5e-7) << row.alpha;
    EXPECT_NEAR(rf::gennorm_B(row.alpha), row.B, 5e-7) << row.alpha;
    EXPECT_NEAR(rf::gennorm_A(row.alpha, 2.0), row.A / 2.0, 5e-7);
  }
  EXPECT_NEAR(rf::gennorm_scale(2.0), std::sqrt(2.0), 1e-14);
}

TEST(Gennorm, KurtosisAndItsInverse) {
  EXPECT_NEAR(rf::gennorm_kurtosis(2.0), 3.0, 1e-12);
  EXPECT_NEAR(rf::gennorm_kurtosis(1.92), 3.085, 5e-4);
  EXPECT_NEAR(rf::gennorm_kurtosis(1.41), 3.990, 5e-4);
  for (double a : {0.5, 1.0, 1.41, 2.0, 5.0}) {
    EXPECT_NEAR(rf::alpha_from_kurtosis(rf::gennorm_kurtosis(a)), a, 1e-9);
  }
}

TEST(Gennorm, DefaultFitRecoversAlpha) {
  const double lo = -8.0, hi = 8.0;
  int k = 0;
  for (double alpha : {1.0, 1.41, 1.92, 2.0}) {
    auto rng = rt::make_rng(2024, k++);
    const auto x = rt::draw(rng.get(), alpha, 100000);
    const auto h = rt::histogram(x, lo, hi, 200);
    const auto t0 = std::chrono::steady_clock::now();
    const auto f = rf::fit_gennorm(h, lo, hi);
    const double ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    ASSERT_TRUE(f.converged) << f.message;
    ASSERT_TRUE(f.covariance_ok) << f.message;
    EXPECT_LT(std::abs(f.alpha - alpha) / f.alpha_error, 3.0) << alpha;
    EXPECT_NEAR(f.sigma, 1.0, 5.0 * f.sigma_error + 1e-3);
    EXPECT_EQ(f.bins_used, 200);
    EXPECT_EQ(f.ndf, 200 - 1 - 2);
    EXPECT_LT(f.chi2_lambda / f.ndf, 1.6);
    EXPECT_EQ(f.covariance.rows(), 2);
    EXPECT_NEAR(f.A, rf::gennorm_A(f.alpha, f.sigma), 1e-14);
    EXPECT_FALSE(f.method.empty());
    std::printf(
        "alpha %.2f: fit %.4f +- %.4f  sigma %.4f  chi2/ndf %.1f/%d  evals %d (%d NLL)  %.1f ms\n",
        alpha, f.alpha, f.alpha_error, f.sigma, f.chi2_lambda, f.ndf, f.evaluations,
        f.likelihood_evaluations, ms);
    // The unbinned profile likelihood agrees.
    const auto u = rf::fit_gennorm_unbinned(x);
    ASSERT_TRUE(u.converged) << u.message;
    EXPECT_LT(std::abs(u.alpha - alpha) / u.alpha_error, 3.0) << alpha;
    EXPECT_NEAR(u.alpha, f.alpha, 0.5 * f.alpha_error);
    EXPECT_NEAR(u.alpha_error / f.alpha_error, 1.0, 0.1);
    EXPECT_NEAR(u.sigma, 1.0, 0.01);
  }
}

TEST(Gennorm, AlgorithmsAndOptionsAgree) {
  auto rng = rt::make_rng(77, 0);
  const auto x = rt::draw(rng.get(), 1.5, 20000);
  const auto h = rt::histogram(x, -6.0, 6.0, 60);
  const auto a = rf::fit_gennorm(h, -6.0, 6.0);
  rf::GennormFitOptions ob;
  ob.algorithm = rf::FitAlgorithm::lbfgs;
  const auto b = rf::fit_gennorm(h, -6.0, 6.0, ob);
  ASSERT_TRUE(a.converged && b.converged) << a.message << " / " << b.message;
  EXPECT_NEAR(a.alpha, b.alpha, 1e-4 * a.alpha_error + 1e-6);
  EXPECT_NEAR(a.chi2_lambda, b.chi2_lambda, 1e-6);
  std::printf("BOBYQA %d calls (%d NLL), LBFGS %d calls\n", a.evaluations, a.likelihood_evaluations,
              b.evaluations);
  // Free location: same alpha within errors, location near 0, 3x3 covariance.
  rf::GennormFitOptions ol;
  ol.free_location = true;
  const auto l = rf::fit_gennorm(h, -6.0, 6.0, ol);
  ASSERT_TRUE(l.converged) << l.message;
  EXPECT_EQ(l.covariance.rows(), 3);
  EXPECT_EQ(l.parameter_names.size(), 3u);
  EXPECT_NEAR(l.location, 0.0, 3.0 * l.location_error);
  EXPECT_NEAR(l.alpha, a.alpha, 0.2 * a.alpha_error);
  EXPECT_EQ(l.ndf, 60 - 1 - 3);
  // Integer counts give the same fit.
  std::vector<std::uint64_t> hu(h.begin(), h.end());
  const auto u = rf::fit_gennorm(std::span<const std::uint64_t>(hu), -6.0, 6.0);
  EXPECT_EQ(u.alpha, a.alpha);
  // chi2_lambda at the optimum is what gennorm_chi2_lambda says.
  EXPECT_NEAR(rf::gennorm_chi2_lambda({h, -6.0, 6.0}, a.alpha, a.sigma, 0.0), a.chi2_lambda, 1e-9);
}

TEST(Gennorm, FitRangeSelectsWholeBins) {
  auto rng = rt::make_rng(5, 1);
  const auto x = rt::draw(rng.get(), 1.41, 50000);
  const auto h = rt::histogram(x, -8.0, 8.0, 200);  // width 0.08
  rf::GennormFitOptions o;
  o.x_max = 3.0;
  const auto f = rf::fit_gennorm(h, -8.0, 8.0, o);
  ASSERT_TRUE(f.converged) << f.message;
  EXPECT_EQ(f.bins_used, 74);  // 3/0.08 = 37.5: 37 whole bins on each side
  EXPECT_NEAR(f.range_hi, 2.96, 1e-9);
  EXPECT_NEAR(f.range_lo, -2.96, 1e-9);
  EXPECT_LT(std::abs(f.alpha - 1.41) / f.alpha_error, 3.0);

  const auto sys = rf::alpha_vs_fit_range({h, -8.0, 8.0});
  ASSERT_EQ(sys.points.size(), 5u);  // from the core |x| <= 2 out to 6
  EXPECT_EQ(sys.points.front().x_max, 2.0);
  EXPECT_EQ(sys.n_converged, 5);
  for (const auto& p : sys.points) {
    EXPECT_TRUE(p.converged);
    EXPECT_LT(std::abs(p.alpha - 1.41) / p.alpha_error, 3.0) << p.x_max;
  }
  EXPECT_GE(sys.spread, 0.0);
  EXPECT_LT(sys.spread, 3.0 * sys.points.front().alpha_error);
  // The windows of the scan: the core out, then the full range, without repeats.
  EXPECT_EQ(rf::fit_range_windows({h, -8.0, 8.0}), (std::vector<double>{2, 3, 4, 5, 6, 8}));
  EXPECT_EQ(rf::fit_range_windows({h, -5.0, 5.0}), (std::vector<double>{2, 3, 4, 5}));
}

TEST(Gennorm, MalformedInput) {
  const std::vector<double> h = {1, 2, 3};
  EXPECT_THROW(rf::fit_gennorm(h, 1.0, -1.0), std::invalid_argument);
  const std::vector<double> neg = {1, -2, 3, 4, 5};
  EXPECT_THROW(rf::fit_gennorm(neg, -1.0, 1.0), std::invalid_argument);
  const std::vector<double> empty(20, 0.0);
  const auto f = rf::fit_gennorm(empty, -1.0, 1.0);
  EXPECT_FALSE(f.converged);
  EXPECT_FALSE(f.message.empty());
  const auto g = rf::fit_gennorm(h, -1.0, 1.0);
  EXPECT_FALSE(g.converged);  // too few bins
}

TEST(Gennorm, PathologicalInputIsReportedNotFatal) {
  const std::vector<double> huge(20, 1e307);  // total overflows
  EXPECT_THROW(rf::fit_gennorm(huge, -4.0, 4.0), std::invalid_argument);
  const std::vector<double> empty(20, 0.0);
  const auto f = rf::fit_gennorm(empty, -4.0, 4.0);
  EXPECT_FALSE(f.converged);
  const auto g = rf::toy_goodness_of_fit({empty, -4.0, 4.0}, f, {}, 10, 1);
  EXPECT_FALSE(g.ok);
  EXPECT_FALSE(g.message.empty());
  // A single populated bin: a degenerate histogram, no crash, no NaN.
  std::vector<double> spike(40, 0.0);
  spike[20] = 1000.0;
  for (auto alg : {rf::FitAlgorithm::bobyqa, rf::FitAlgorithm::lbfgs}) {
    rf::GennormFitOptions o;
    o.algorithm = alg;
    const auto s = rf::fit_gennorm(spike, -4.0, 4.0, o);
    EXPECT_TRUE(std::isfinite(s.alpha) && std::isfinite(s.sigma) && std::isfinite(s.chi2_lambda))
        << s.message;
    EXPECT_FALSE(s.message.empty());
  }
}

TEST(Gennorm, ToyGoodnessOfFit) {
  auto rng = rt::make_rng(99, 0);
  const auto x = rt::draw(rng.get(), 1.41, 20000);
  const auto h = rt::histogram(x, -6.0, 6.0, 60);
  const auto f = rf::fit_gennorm(h, -6.0, 6.0);
  ASSERT_TRUE(f.converged);
  const auto t0 = std::chrono::steady_clock::now();
  const auto g = rf::toy_goodness_of_fit({h, -6.0, 6.0}, f, {}, 100, 3);
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ASSERT_TRUE(g.ok) << g.message;
  EXPECT_EQ(g.n_valid, 100);
  EXPECT_GT(g.p_value, 0.01);
  std::printf("toy GOF: chi2 %.1f/%d, p_toy %.2f, p_asymptotic %.2f, 100 toys in %.2f s\n",
              g.chi2_observed, f.ndf, g.p_value, g.p_asymptotic, s);
  // Same seed, same answer, on any number of threads (toy t has its own stream).
  const auto g2 = rf::toy_goodness_of_fit({h, -6.0, 6.0}, f, {}, 100, 3, 1);
  const auto g3 = rf::toy_goodness_of_fit({h, -6.0, 6.0}, f, {}, 100, 3, 3);
  EXPECT_EQ(g.n_at_least, g2.n_at_least);
  EXPECT_EQ(g.n_at_least, g3.n_at_least);
  EXPECT_EQ(g.n_valid, g3.n_valid);
  // Under a WorkScope of 2 threads (as the analysis runs them), the same again.
  {
    const rf::WorkScope scope(2, {});
    const auto g4 = rf::toy_goodness_of_fit({h, -6.0, 6.0}, f, {}, 100, 3);
    EXPECT_EQ(g.n_at_least, g4.n_at_least);
  }

  // A bimodal sample is not a generalized normal: p ~ 0.
  std::vector<double> y = rt::draw(rng.get(), 2.0, 20000);
  for (std::size_t i = 0; i < y.size(); ++i) y[i] = 0.6 * y[i] + (i % 2 ? 0.8 : -0.8);
  const auto hb = rt::histogram(y, -6.0, 6.0, 60);
  const auto fb = rf::fit_gennorm(hb, -6.0, 6.0);
  const auto gb = rf::toy_goodness_of_fit({hb, -6.0, 6.0}, fb, {}, 50, 3);
  ASSERT_TRUE(gb.ok) << gb.message;
  EXPECT_EQ(gb.p_value, 0.0);
}

// Law: when the model is true, the reported p-value is uniform. 60 exact generalized-normal
// samples (α = 1.5, 5000 draws, 40 bins over ±6σ), each fitted and given its toy p-value
// (50 toys): the p-values pass a Kolmogorov-Smirnov test of uniformity at the 1 % level
// (D < 1.63/√60 plus the 1/50 grain of the toy p-values), and about 10 % lie below 0.1.
TEST(Gennorm, ToyPValueOfAnExactGeneralizedNormalIsUniform) {
  auto rng = rt::make_rng(4242, 0);
  const int M = 60, toys = 50;
  std::vector<double> p;
  for (int m = 0; m < M; ++m) {
    const auto x = rt::draw(rng.get(), 1.5, 5000);
    const auto h = rt::histogram(x, -6.0, 6.0, 40);
    const auto f = rf::fit_gennorm(h, -6.0, 6.0);
    ASSERT_TRUE(f.converged) << f.message;
    const auto g = rf::toy_goodness_of_fit({h, -6.0, 6.0}, f, {}, toys, 100 + m, 1);
    ASSERT_TRUE(g.ok) << g.message;
    p.push_back(g.p_value);
  }
  std::sort(p.begin(), p.end());
  double D = 0;
  int low = 0;
  for (int i = 0; i < M; ++i) {
    D = std::max({D, std::abs(p[i] - double(i) / M), std::abs(p[i] - double(i + 1) / M)});
    low += p[i] < 0.1;
  }
  std::printf("toy p of %d exact samples: KS D = %.3f, %d below 0.1, median %.2f\n", M, D, low,
              p[M / 2]);
  EXPECT_LT(D, 1.63 / std::sqrt(double(M)) + 1.0 / toys);
  EXPECT_LE(low, 14);  // binomial(60, 0.1): mean 6, P(>= 15) < 0.1 %
}

// Snapshots of a gas a collision apart repeat most velocities, so the merged histogram's
// counts scatter more than Poisson (what an elastic run gives). Law: for an exact Gaussian
// stream the toy p-value with the dispersion measured over time blocks is not small; toys of
// independent samples (dispersion 1) reject the same exact model in most seeds.
TEST(Gennorm, ToyPValueOfCorrelatedSnapshotsOfAnExactGaussianIsNotSmall) {
  const int M = 16, toys = 40, units = 16, snapshots = 50, n = 256;
  const double keep = 0.6;  // fraction of values a snapshot repeats from the one before
  int low_dispersed = 0, low_independent = 0;
  std::vector<double> p, phis;
  for (int m = 0; m < M; ++m) {
    auto rng = rt::make_rng(777, static_cast<std::uint64_t>(m));
    std::vector<std::vector<double>> unit_counts;
    std::vector<double> h(200, 0.0), x = rt::draw(rng.get(), 2.0, n);
    for (int u = 0; u < units; ++u) {
      std::vector<double> all;
      for (int s = 0; s < snapshots; ++s) {
        for (auto& v : x)
          if (gsl_rng_uniform(rng.get()) >= keep) v = gsl_ran_gaussian(rng.get(), 1.0);
        all.insert(all.end(), x.begin(), x.end());
      }
      unit_counts.push_back(rt::histogram(all, -8.0, 8.0, 200));
      for (std::size_t i = 0; i < h.size(); ++i) h[i] += unit_counts.back()[i];
    }
    const rf::HistogramView view{h, -8.0, 8.0};
    const auto f = rf::fit_gennorm(view);
    ASSERT_TRUE(f.converged) << f.message;
    const double phi = rf::count_dispersion(view, unit_counts, f);
    phis.push_back(phi);
    const auto g = rf::toy_goodness_of_fit(view, f, {}, toys, 300 + m, 1, phi);
    const auto g1 = rf::toy_goodness_of_fit(view, f, {}, toys, 300 + m, 1);
    ASSERT_TRUE(g.ok && g1.ok) << g.message << g1.message;
    EXPECT_EQ(g.dispersion, std::max(phi, 1.0));
    p.push_back(g.p_value);
    low_dispersed += g.p_value < 0.01 + 1e-12;
    low_independent += g1.p_value < 0.01 + 1e-12;
  }
  std::sort(p.begin(), p.end());
  std::sort(phis.begin(), phis.end());
  std::printf(
      "%d correlated exact Gaussians: dispersion median %.2f, p < 0.01 in %d with it, "
      "in %d without; median p %.2f\n",
      M, phis[M / 2], low_dispersed, low_independent, p[M / 2]);
  // Repeating a fraction k of values: Var = mu (1 + k) / (1 - k) = 4 mu at k = 0.6.
  EXPECT_NEAR(phis[M / 2], (1 + keep) / (1 - keep), 0.6);
  EXPECT_LE(low_dispersed, 2);  // binomial(16, 0.01 + 1/toys): P(>= 3) ~ 6 %, in practice less
  EXPECT_GE(low_independent, M / 2);
  EXPECT_GT(p[M / 2], 0.2);
}

// Independent samples: the dispersion over units is 1 within its scatter, so the toys are
// those of the multinomial law (the uniform p-value of the test above stays as it was).
TEST(Gennorm, CountDispersionOfIndependentSamplesIsOne) {
  auto rng = rt::make_rng(99, 0);
  std::vector<std::vector<double>> unit_counts;
  std::vector<double> h(200, 0.0);
  for (int u = 0; u < 32; ++u) {
    unit_counts.push_back(rt::histogram(rt::draw(rng.get(), 1.5, 20000), -8.0, 8.0, 200));
    for (std::size_t i = 0; i < h.size(); ++i) h[i] += unit_counts.back()[i];
  }
  const rf::HistogramView view{h, -8.0, 8.0};
  const auto f = rf::fit_gennorm(view);
  ASSERT_TRUE(f.converged);
  // Mean of ~100 bins of a chi2_31/31 ratio: SD ~ 0.25/sqrt(100).
  EXPECT_NEAR(rf::count_dispersion(view, unit_counts, f), 1.0, 0.08);
  EXPECT_EQ(rf::count_dispersion(view, {unit_counts.begin(), 1}, f), 1.0);  // one unit
}

#include "studies.hpp"

TEST(GennormStudy, DefaultFitUnbiasedLeastSquaresBiased) {
  // docs/statistics.md toy study: alpha = 1.5, 60 bins over +-6 sigma, 2e4 samples, 200 sets.
  const auto s = rt::bias_study(1.5, 200, 20000, 60, 6.0, 31337);
  EXPECT_EQ(s.failed, 0);
  EXPECT_LT(std::abs(s.fit.mean), 0.1 * s.fit.sd);
  EXPECT_GT(s.pull.sd, 0.85);
  EXPECT_LT(s.pull.sd, 1.15);
  EXPECT_GT(s.least_sq.mean, 0.3 * s.least_sq.sd);
  EXPECT_GT(s.least_sq.mean, std::abs(s.fit.mean));
}

TEST(GennormStudy, DefaultFitUnbiasedWithManyEmptyBins) {
  // 200 bins over +-8 sigma at 2e4 samples: the tails are mostly empty bins.
  const auto s = rt::bias_study(1.41, 200, 20000, 200, 8.0, 2718);
  EXPECT_EQ(s.failed, 0);
  EXPECT_LT(std::abs(s.fit.mean), 0.1 * s.fit.sd);
  EXPECT_GT(s.pull.sd, 0.85);
  EXPECT_LT(s.pull.sd, 1.15);
}

TEST(GennormStudy, BootstrapCoverageSmall) {
  // Smaller version of the long test (100 ensembles instead of 200, B = 100): the binomial
  // error of the coverage is 4.7 %, hence the wider band; the long test uses 0.60-0.76.
  const auto c = rt::coverage_study(1.5, 100, 16, 1250, 100, 60, 6.0, 4242);
  EXPECT_EQ(c.failed, 0);
  EXPECT_GE(c.fraction(c.in_percentile68), 0.55);
  EXPECT_LE(c.fraction(c.in_percentile68), 0.80);
  EXPECT_NEAR(c.se.mean / c.estimate.sd, 1.0, 0.25);
}

TEST(GennormStudy, BootstrapOfFitsIsThreadCountIndependent) {
  std::vector<std::vector<double>> h;
  for (int r = 0; r < 8; ++r) {
    auto rng = rt::make_rng(555, static_cast<std::uint64_t>(r));
    h.push_back(rt::histogram(rt::draw(rng.get(), 1.2, 2000), -6.0, 6.0, 60));
  }
  auto stat = [&](std::span<const int> m) {
    std::vector<double> c(60, 0.0);
    for (std::size_t r = 0; r < h.size(); ++r) {
      for (std::size_t i = 0; i < 60; ++i) c[i] += m[r] * h[r][i];
    }
    return rf::fit_gennorm(c, -6.0, 6.0).alpha;
  };
  const auto a = rf::bootstrap(8, stat, 40, 17, 1);
  const auto b = rf::bootstrap(8, stat, 40, 17, 2);
  ASSERT_EQ(a.resamples.size(), b.resamples.size());
  for (std::size_t i = 0; i < a.resamples.size(); ++i) EXPECT_EQ(a.resamples[i], b.resamples[i]);
  EXPECT_EQ(a.bca_68.lo, b.bca_68.lo);
  EXPECT_EQ(a.jackknife, b.jackknife);
}
