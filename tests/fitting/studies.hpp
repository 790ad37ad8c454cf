// Toy studies shared by the default and the long fitting tests (fixed seeds: deterministic).
#pragma once

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <vector>

#include "fitting/bootstrap.hpp"
#include "fitting/gennorm_fit.hpp"
#include "synth.hpp"

namespace roughgas::fitting::test {

struct BiasStudy {
  int sets = 0, failed = 0;
  Summary fit;       // default fit: alpha-hat
  Summary pull;      // (alpha-hat - alpha)/error of the default fit
  Summary least_sq;  // the paper's least-squares fit
  Summary unbinned;  // unbinned profile likelihood
  double bias() const { return fit.mean; }
};

// alpha-hat - alpha over `sets` synthetic histograms of n samples each.
inline BiasStudy bias_study(double alpha, int sets, std::size_t n, std::size_t bins, double x_hi,
                            std::uint64_t seed, bool with_unbinned = false) {
  std::vector<double> d, p, ls, ub;
  BiasStudy s;
  s.sets = sets;
  for (int k = 0; k < sets; ++k) {
    auto rng = make_rng(seed, static_cast<std::uint64_t>(k));
    const auto x = draw(rng.get(), alpha, n);
    const auto h = histogram(x, -x_hi, x_hi, bins);
    const auto f = fit_gennorm(h, -x_hi, x_hi);
    const auto l = fit_paper_least_squares({h, -x_hi, x_hi});
    if (!f.converged || !f.covariance_ok || !l.converged) {
      ++s.failed;
      continue;
    }
    d.push_back(f.alpha - alpha);
    p.push_back((f.alpha - alpha) / f.alpha_error);
    ls.push_back(l.alpha - alpha);
    if (with_unbinned) ub.push_back(fit_gennorm_unbinned(x).alpha - alpha);
  }
  s.fit = summarise(d);
  s.pull = summarise(p);
  s.least_sq = summarise(ls);
  if (with_unbinned) s.unbinned = summarise(ub);
  std::printf(
      "bias study alpha=%.2f, %d sets x %zu samples, %zu bins over +-%.0f: default bias %+.5f "
      "(%.3f spread, spread %.5f), pull mean %+.3f sd %.3f; least squares bias %+.5f (%.3f of "
      "its spread %.5f)",
      alpha, sets, n, bins, x_hi, s.fit.mean, s.fit.mean / s.fit.sd, s.fit.sd, s.pull.mean,
      s.pull.sd, s.least_sq.mean, s.least_sq.mean / s.least_sq.sd, s.least_sq.sd);
  if (with_unbinned) {
    std::printf("; unbinned bias %+.5f (%.3f spread)", s.unbinned.mean,
                s.unbinned.mean / s.unbinned.sd);
  }
  std::printf("; failed %d\n", s.failed);
  return s;
}

struct CoverageStudy {
  int ensembles = 0, failed = 0;
  int in_percentile68 = 0, in_basic68 = 0, in_bca68 = 0, in_percentile95 = 0, bca_invalid = 0;
  Summary estimate;  // full-sample alpha-hat over ensembles
  Summary se;        // bootstrap standard errors
  double fraction(int k) const { return static_cast<double>(k) / (ensembles - failed); }
};

// Each ensemble: `replicas` replicas of n samples histogrammed per replica; bootstrap over
// replicas of the default fit on the merged histogram.
inline CoverageStudy coverage_study(double alpha, int ensembles, int replicas, std::size_t n,
                                    int resamples, std::size_t bins, double x_hi,
                                    std::uint64_t seed, int threads = 1) {
  CoverageStudy c;
  c.ensembles = ensembles;
  std::vector<double> est, ses;
  for (int e = 0; e < ensembles; ++e) {
    std::vector<std::vector<double>> h(static_cast<std::size_t>(replicas));
    for (int r = 0; r < replicas; ++r) {
      auto rng = make_rng(seed, static_cast<std::uint64_t>(e) * 1000 + r);
      h[static_cast<std::size_t>(r)] = histogram(draw(rng.get(), alpha, n), -x_hi, x_hi, bins);
    }
    auto merge = [&](std::span<const int> m) {
      std::vector<double> out(bins, 0.0);
      for (std::size_t r = 0; r < h.size(); ++r) {
        if (m[r] == 0) continue;
        for (std::size_t i = 0; i < bins; ++i) out[i] += m[r] * h[r][i];
      }
      return out;
    };
    const std::vector<int> ones(static_cast<std::size_t>(replicas), 1);
    const auto full = fit_gennorm(merge(ones), -x_hi, x_hi);
    if (!full.converged) {
      ++c.failed;
      continue;
    }
    GennormFitOptions o;
    o.alpha_start = full.alpha;  // resample fits start near their optimum
    o.sigma_start = full.sigma;
    o.compute_covariance = false;
    auto stat = [&](std::span<const int> m) {
      const auto f = fit_gennorm(merge(m), -x_hi, x_hi, o);
      if (!f.converged) throw std::runtime_error(f.message);
      return f.alpha;
    };
    const auto b = bootstrap(replicas, stat, resamples,
                             stream_seed(seed ^ 0xB007ULL, static_cast<std::uint64_t>(e)), threads);
    if (!b.ok) {
      ++c.failed;
      continue;
    }
    est.push_back(b.estimate);
    ses.push_back(b.standard_error);
    c.in_percentile68 += b.percentile_68.contains(alpha);
    c.in_basic68 += b.basic_68.contains(alpha);
    c.in_bca68 += b.bca_68.contains(alpha);
    c.in_percentile95 += b.percentile_95.contains(alpha);
    c.bca_invalid += !b.bca_valid;
  }
  c.estimate = summarise(est);
  c.se = summarise(ses);
  std::printf(
      "coverage alpha=%.2f: %d ensembles x %d replicas x %zu samples, B=%d: 68%% percentile "
      "%.3f, basic %.3f, BCa %.3f (invalid %d); 95%% percentile %.3f; mean SE %.5f vs spread of "
      "estimates %.5f; failed %d\n",
      alpha, ensembles, replicas, n, resamples, c.fraction(c.in_percentile68),
      c.fraction(c.in_basic68), c.fraction(c.in_bca68), c.bca_invalid,
      c.fraction(c.in_percentile95), c.se.mean, c.estimate.sd, c.failed);
  return c;
}

}  // namespace roughgas::fitting::test
