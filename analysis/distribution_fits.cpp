#include "analysis/distribution_fits.hpp"

#include <cmath>

#include "analysis/estimates.hpp"
#include "fitting/bootstrap.hpp"
#include "fitting/gennorm_fit.hpp"
#include "format/value_error.hpp"
#include "stats/blocking.hpp"

namespace roughgas::analysis {

namespace {

std::vector<double> as_doubles(const stats::Histogram& h) {
  return {h.counts().begin(), h.counts().end()};
}

Interval interval(const fitting::Interval& i) {
  return {i.lo, i.hi};
}

FitRecord fit_record(const fitting::GennormFitResult& fit) {
  FitRecord f;
  f.method = fit.method;
  f.message = fit.message;
  f.alpha = fit.alpha;
  f.alpha_hessian_error = fit.alpha_error;
  f.sigma = fit.sigma;
  f.A = fit.A;
  f.B = fit.B;
  f.chi2_lambda = fit.chi2_lambda;
  f.events = fit.events;
  f.ndf = fit.ndf;
  f.converged = fit.converged;
  f.range = {fit.range_lo, fit.range_hi};
  return f;
}

// The bootstrap over whole replicas (the independent unit) of the fitted alpha.
Observable bootstrapped_alpha(const fitting::GennormFitResult& fit, bool omega,
                              std::span<const ReplicaResult> all, const std::vector<int>& ok_index,
                              const AnalysisOptions& options, std::uint64_t seed) {
  const auto statistic = [&](std::span<const int> mult) {
    std::vector<int> weights(all.size(), 0);
    for (std::size_t k = 0; k < ok_index.size(); ++k) weights[ok_index[k]] = mult[k];
    const auto h = merged_histogram(all, omega, weights);
    const auto c = as_doubles(*h);
    fitting::GennormFitOptions fo;
    fo.compute_covariance = false;
    fo.stop = options.interrupt;
    fo.alpha_start = fit.alpha;
    fo.sigma_start = fit.sigma;
    const auto f = fitting::fit_gennorm(fitting::HistogramView{c, h->lo(), h->hi()}, fo);
    return f.converged ? f.alpha : NAN;
  };
  const auto b =
      fitting::bootstrap(static_cast<int>(ok_index.size()), statistic, options.bootstrap_resamples,
                         seed, options.threads, options.interrupt);
  // The bootstrap variance of a mean over n units is low by (n - 1)/n; undo that (with 16
  // replicas it brings the 68 % coverage from ~0.62 back to ~0.68 in the fitting tests).
  const double n = static_cast<double>(ok_index.size());
  const double error = b.standard_error * std::sqrt(n / (n - 1.0));
  Observable o;
  o.value = fit.alpha;
  o.error = error;
  o.text = format::pdg_text(fit.alpha, error, error_digits(ok_index.size()));
  o.method = fit.method + "; error: SD of " + std::to_string(b.n_valid) +
             " bootstrap resamples of " + std::to_string(ok_index.size()) +
             " replicas, times sqrt(n/(n-1))" + (b.note.empty() ? "" : " (" + b.note + ")");
  BootstrapRecord rec;
  rec.interval_68 = interval(b.bca_valid ? b.bca_68 : b.percentile_68);
  rec.interval_68_kind = b.bca_valid ? "BCa" : "percentile (BCa degenerate)";
  rec.interval_95 = interval(b.bca_valid ? b.bca_95 : b.percentile_95);
  rec.percentile_68 = interval(b.percentile_68);
  rec.basic_68 = interval(b.basic_68);
  rec.bias = b.bias;
  rec.resamples = b.n_resamples;
  rec.resamples_failed = b.n_failed;
  o.bootstrap = rec;
  return o;
}

void add_one(const std::string& name, bool omega, std::span<const ReplicaResult> all,
             const std::vector<int>& ok_index, const AnalysisOptions& options, Summary& summary) {
  const auto merged = merged_histogram(all, omega);
  if (!merged || merged->in_range() == 0) return;
  const auto counts = as_doubles(*merged);
  const fitting::HistogramView view{counts, merged->lo(), merged->hi()};
  fitting::GennormFitOptions base;
  base.stop = options.interrupt;
  const auto stopped = [&] { return options.interrupt && options.interrupt->load(); };
  const auto fit = fitting::fit_gennorm(view, base);
  if (stopped()) return;
  auto& obs = summary.observables;
  DistributionFits& fits = summary.fits[name];
  fits.fit = fit_record(fit);
  const std::string key = "alpha_" + name;
  if (!fit.converged) {
    Observable o;
    o.value = fit.alpha;
    o.text = "fit did not converge: " + fit.message;
    o.method = fit.method;
    obs[key] = o;
    return;
  }

  Observable alpha;
  if (ok_index.size() >= 2 && options.bootstrap_resamples > 0) {
    alpha = bootstrapped_alpha(fit, omega, all, ok_index, options, summary.seed * 2 + omega);
  } else {
    alpha.value = fit.alpha;
    alpha.error = fit.alpha_error;
    alpha.text = format::pdg_text(fit.alpha, fit.alpha_error, 1);
    alpha.method = fit.method +
                   "; error from the likelihood Hessian (fewer than 2 replicas: no bootstrap, "
                   "samples within a replica are correlated, so this error is too small)";
  }
  // Fit-range systematic: alpha is set mostly by the tails.
  if (stopped()) return;
  const auto sys = fitting::alpha_vs_fit_range(view, fitting::kDefaultFitRanges, base);
  for (const auto& p : sys.points)
    fits.alpha_vs_range.push_back({p.x_max, p.alpha, p.alpha_error, p.converged});
  alpha.systematic_fit_range = sys.spread;
  obs[key] = alpha;

  // The paper's fit (A, B, alpha free, least squares): kept for comparison, biased.
  fitting::PaperFitOptions paper_options;
  paper_options.stop = options.interrupt;
  const auto paper = fitting::fit_paper_least_squares(view, paper_options);
  if (paper.converged) {
    obs[key + "_paper_fit"] = make_observable(
        paper.alpha, paper.alpha_error, ok_index.size(),
        paper.method + "; error from the fit covariance; biased (see docs/statistics.md)");
  }
  fits.paper = PaperFitRecord{paper.A,   paper.B,         paper.alpha, paper.chi2,
                              paper.ndf, paper.converged, paper.method};
  if (options.toys > 0) {
    const auto g = fitting::toy_goodness_of_fit(view, fit, base, options.toys, summary.seed + 7);
    fits.fit.p_value_toys = g.p_value;
    fits.fit.toys = g.n_valid;
  }

  // Kurtosis of the scaled component, merged over replicas; error from the replica spread.
  stats::Moments merged_m;
  std::vector<double> per;
  for (int i : ok_index) {
    const auto& m = omega ? all[i].omega_scaled : all[i].v_scaled;
    merged_m.merge(m);
    per.push_back(m.kurtosis());
  }
  const auto se = stats::replica_mean_se(per);
  const double K = merged_m.kurtosis();
  Observable kurtosis =
      make_observable(K, se.available ? se.se : NAN, ok_index.size(),
                      "kurtosis of (x - <x>)/sigma per snapshot, moments merged over replicas; "
                      "error from the spread of replica kurtoses");
  kurtosis.alpha_from_kurtosis = fitting::alpha_from_kurtosis(K);
  obs["kurtosis_" + name] = kurtosis;
}

}  // namespace

void add_distribution_fits(const Scene& scene, std::span<const ReplicaResult> results,
                           const AnalysisOptions& options, Summary& summary) {
  std::vector<int> ok_index;
  for (std::size_t i = 0; i < results.size(); ++i)
    if (results[i].ok() && results[i].series.size() >= 2) ok_index.push_back(static_cast<int>(i));
  if (scene.observe.hist_omega && scene.model.has_rotation())
    add_one("omega", true, results, ok_index, options, summary);
  if (scene.observe.hist_v) add_one("v", false, results, ok_index, options, summary);
}

}  // namespace roughgas::analysis
