#include "analysis/distribution_fits.hpp"

#include <cmath>

#include "stats/blocking.hpp"
#include "fitting/bootstrap.hpp"
#include "format/value_error.hpp"
#include "fitting/gennorm_fit.hpp"

namespace roughgas::app {

using nlohmann::json;

namespace {

std::vector<double> as_doubles(const stats::Histogram& h) {
  return {h.counts().begin(), h.counts().end()};
}

json interval_json(const fitting::Interval& i) {
  return json::array({i.lo, i.hi});
}

void add_one(const char* name, bool omega, const std::vector<ReplicaResult>& all,
             const std::vector<int>& ok_index, const AnalysisOptions& options, json& summary) {
  const std::vector<int> none;
  const auto merged = merged_histogram(all, omega);
  if (!merged || merged->in_range() == 0) return;
  const auto counts = as_doubles(*merged);
  const fitting::HistogramView view{counts, merged->lo(), merged->hi()};
  const auto fit = fitting::fit_gennorm(view);
  const int digits = ok_index.size() < 10 ? 1 : 2;
  json& obs = summary["observables"];
  json& fits = summary["fits"][omega ? "omega" : "v"];
  fits["default"] = {{"method", fit.method},
                     {"alpha", fit.alpha},
                     {"alpha_hessian_error", fit.alpha_error},
                     {"sigma", fit.sigma},
                     {"A", fit.A},
                     {"B", fit.B},
                     {"chi2_lambda", fit.chi2_lambda},
                     {"ndf", fit.ndf},
                     {"converged", fit.converged},
                     {"message", fit.message},
                     {"events", fit.events},
                     {"range", {fit.range_lo, fit.range_hi}}};
  const std::string key = std::string("alpha_") + name;
  if (!fit.converged) {
    obs[key] = {{"value", fit.alpha},
                {"text", "fit did not converge: " + fit.message},
                {"method", fit.method}};
    return;
  }

  // Bootstrap over whole replicas: the replica is the independent unit.
  json entry;
  if (ok_index.size() >= 2 && options.bootstrap_resamples > 0) {
    const auto statistic = [&](std::span<const int> mult) {
      std::vector<int> weights(all.size(), 0);
      for (std::size_t k = 0; k < ok_index.size(); ++k) weights[ok_index[k]] = mult[k];
      const auto h = merged_histogram(all, omega, weights);
      const auto c = as_doubles(*h);
      fitting::GennormFitOptions fo;
      fo.compute_covariance = false;
      fo.alpha_start = fit.alpha;
      fo.sigma_start = fit.sigma;
      const auto f = fitting::fit_gennorm(fitting::HistogramView{c, h->lo(), h->hi()}, fo);
      return f.converged ? f.alpha : NAN;
    };
    const std::uint64_t seed = summary["seed"].get<std::uint64_t>() * 2 + (omega ? 1 : 0);
    const auto b = fitting::bootstrap(static_cast<int>(ok_index.size()), statistic,
                                      options.bootstrap_resamples, seed, options.threads);
    // The bootstrap variance of a mean over n units is low by (n - 1)/n; undo that (with 16
    // replicas it brings the 68 % coverage from ~0.62 back to ~0.68 in the fitting tests).
    const double n = static_cast<double>(ok_index.size());
    const double error = b.standard_error * std::sqrt(n / (n - 1.0));
    entry = {{"value", fit.alpha},
             {"error", error},
             {"text", format::pdg_text(fit.alpha, error, digits)},
             {"interval_68", interval_json(b.bca_valid ? b.bca_68 : b.percentile_68)},
             {"interval_68_kind", b.bca_valid ? "BCa" : "percentile (BCa degenerate)"},
             {"interval_95", interval_json(b.bca_valid ? b.bca_95 : b.percentile_95)},
             {"percentile_68", interval_json(b.percentile_68)},
             {"basic_68", interval_json(b.basic_68)},
             {"bootstrap_bias", b.bias},
             {"resamples", b.n_resamples},
             {"resamples_failed", b.n_failed},
             {"method", fit.method + "; error: SD of " + std::to_string(b.n_valid) +
                            " bootstrap resamples of " + std::to_string(ok_index.size()) +
                            " replicas, times sqrt(n/(n-1))" +
                            (b.note.empty() ? "" : " (" + b.note + ")")}};
  } else {
    entry = {{"value", fit.alpha},
             {"error", fit.alpha_error},
             {"text", format::pdg_text(fit.alpha, fit.alpha_error, 1)},
             {"method", fit.method + "; error from the likelihood Hessian (fewer than 2 replicas: "
                                     "no bootstrap, samples within a replica are correlated, so "
                                     "this error is too small)"}};
  }
  // Fit-range systematic: alpha is set mostly by the tails.
  const auto sys = fitting::alpha_vs_fit_range(view);
  json pts = json::array();
  for (const auto& p : sys.points)
    pts.push_back({{"x_max", p.x_max},
                   {"alpha", p.alpha},
                   {"alpha_error", p.alpha_error},
                   {"converged", p.converged}});
  entry["systematic_fit_range"] = sys.spread;
  obs[key] = entry;
  fits["alpha_vs_range"] = pts;

  // The paper's fit (A, B, alpha free, least squares): kept for comparison, biased.
  const auto paper = fitting::fit_paper_least_squares(view);
  if (paper.converged) {
    obs[key + "_paper_fit"] = {
        {"value", paper.alpha},
        {"error", paper.alpha_error},
        {"text", format::pdg_text(paper.alpha, paper.alpha_error, digits)},
        {"method", paper.method + "; error from the fit covariance; biased (see statistics.md)"}};
  }
  fits["paper"] = {{"A", paper.A},          {"B", paper.B},     {"alpha", paper.alpha},
                   {"chi2", paper.chi2},    {"ndf", paper.ndf}, {"converged", paper.converged},
                   {"method", paper.method}};
  if (options.toys > 0) {
    const auto g = fitting::toy_goodness_of_fit(view, fit, {}, options.toys,
                                                summary["seed"].get<std::uint64_t>() + 7);
    fits["default"]["p_value_toys"] = g.p_value;
    fits["default"]["toys"] = g.n_valid;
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
  obs[std::string("kurtosis_") + name] = {
      {"value", K},
      {"error", se.available ? se.se : NAN},
      {"text", format::pdg_text(K, se.available ? se.se : NAN, digits)},
      {"alpha_from_kurtosis", fitting::alpha_from_kurtosis(K)},
      {"method",
       "kurtosis of (x - <x>)/sigma per snapshot, moments merged over replicas; error "
       "from the spread of replica kurtoses"}};
  if (!se.available) obs[std::string("kurtosis_") + name].erase("error");
}

}  // namespace

void add_distribution_observables(const Scene& scene, const std::vector<ReplicaResult>& results,
                                  std::size_t, const AnalysisOptions& options, json& summary) {
  std::vector<int> ok_index;
  for (std::size_t i = 0; i < results.size(); ++i)
    if (results[i].ok() && results[i].series.size() >= 2) ok_index.push_back(static_cast<int>(i));
  if (scene.observe.hist_omega && scene.model.has_rotation())
    add_one("omega", true, results, ok_index, options, summary);
  if (scene.observe.hist_v) add_one("v", false, results, ok_index, options, summary);
}

}  // namespace roughgas::app
