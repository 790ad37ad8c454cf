#include "analysis/distribution_fits.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <functional>
#include <optional>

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

// The resampling unit of a shape observable: one time block of one replica (or the whole
// replica when it keeps no blocks). Consecutive blocks span many correlation times, so units
// are close to independent; their number (replicas x blocks) makes the error itself precise.
struct ShapeUnit {
  int replica = 0;  // position among the successful replicas
  const stats::Moments* moments = nullptr;
  const stats::Histogram* histogram = nullptr;
};

struct ShapeUnits {
  std::vector<ShapeUnit> units;
  int replicas = 0;
  bool blocked = false;  // false: some replica keeps no time blocks (units = replicas)
};

// A replica's time blocks as units; false when it keeps none (replicas.bin of an older
// version) or a block lacks the histogram.
bool add_blocks(const ReplicaResult& r, int replica, bool omega, std::vector<ShapeUnit>& out) {
  if (r.shape_blocks.empty()) return false;
  for (const auto& b : r.shape_blocks) {
    const auto& h = omega ? b.h_omega : b.h_v;
    if (!h) return false;
    out.push_back({replica, omega ? &b.omega_scaled : &b.v_scaled, &*h});
  }
  return true;
}

ShapeUnits shape_units(std::span<const ReplicaResult> all, const std::vector<int>& ok_index,
                       bool omega) {
  ShapeUnits u;
  u.replicas = static_cast<int>(ok_index.size());
  u.blocked = true;
  for (std::size_t k = 0; k < ok_index.size(); ++k) {
    std::vector<ShapeUnit> blocks;
    if (!add_blocks(all[ok_index[k]], static_cast<int>(k), omega, blocks) || blocks.size() < 2) {
      u.blocked = false;
      break;
    }
    u.units.insert(u.units.end(), blocks.begin(), blocks.end());
  }
  if (!u.blocked) {
    u.units.clear();
    for (std::size_t k = 0; k < ok_index.size(); ++k) {
      const auto& r = all[ok_index[k]];
      const auto& h = omega ? r.h_omega : r.h_v;
      u.units.push_back(
          {static_cast<int>(k), omega ? &r.omega_scaled : &r.v_scaled, h ? &*h : nullptr});
    }
  }
  return u;
}

// Replicas in at most this many contiguous groups for the delete-a-group jackknife.
constexpr int kMaxReplicaJackknifeGroups = 32;

// Delete-a-group jackknife over replicas of a statistic of unit multiplicities: the
// replica-level error, which sees correlation between the blocks of one replica.
double replica_jackknife_se(const ShapeUnits& u,
                            const std::function<double(std::span<const int>)>& statistic,
                            int threads, const std::atomic<bool>* stop) {
  const int G = std::min(u.replicas, kMaxReplicaJackknifeGroups);
  if (G < 2) return NAN;
  std::vector<int> group_of(u.units.size());
  for (std::size_t i = 0; i < u.units.size(); ++i)
    group_of[i] = u.units[i].replica * G / u.replicas;
  const auto values = fitting::grouped_jackknife(group_of, G, statistic, threads, stop);
  if (std::any_of(values.begin(), values.end(), [](double v) { return std::isnan(v); })) return NAN;
  return fitting::jackknife_standard_error(values);
}

BootstrapRecord bootstrap_record(const fitting::BootstrapResult& b) {
  BootstrapRecord rec;
  rec.interval_68 = interval(b.bca_valid ? b.bca_68 : b.percentile_68);
  rec.interval_68_kind = b.bca_valid ? "BCa" : "percentile (BCa degenerate)";
  rec.interval_95 = interval(b.bca_valid ? b.bca_95 : b.percentile_95);
  rec.percentile_68 = interval(b.percentile_68);
  rec.basic_68 = interval(b.basic_68);
  rec.bias = b.bias;
  rec.resamples = b.n_resamples;
  rec.resamples_failed = b.n_failed;
  return rec;
}

// A shape observable (fitted alpha, kurtosis) with its error: the larger of a bootstrap over
// (replica, time-block) units and a jackknife over replicas (docs/statistics.md).
Observable shape_observable(double value, const std::string& what, const ShapeUnits& u,
                            const std::function<double(std::span<const int>)>& statistic,
                            const AnalysisOptions& options, std::uint64_t seed) {
  const int U = static_cast<int>(u.units.size());
  const auto b = fitting::bootstrap(U, statistic, options.bootstrap_resamples, seed,
                                    options.threads, options.interrupt);
  // The bootstrap variance of a mean over n units is low by (n - 1)/n; undo that.
  const double se_units = b.standard_error * std::sqrt(U / (U - 1.0));
  const double se_replicas =
      u.blocked ? replica_jackknife_se(u, statistic, options.threads, options.interrupt) : NAN;
  double error = se_units;
  if (std::isfinite(se_replicas)) error = std::max(error, se_replicas);
  if (!b.ok) error = NAN;
  Observable o;
  o.value = value;
  if (std::isfinite(error)) o.error = error;
  o.text = format::pdg_text(value, error, error_digits(static_cast<std::size_t>(u.replicas)));
  char buf[1400];  // `what` may be several hundred characters (a3's method)
  if (u.blocked) {
    const int G = std::min(u.replicas, kMaxReplicaJackknifeGroups);
    std::snprintf(buf, sizeof buf,
                  "%s; error = larger of a bootstrap over %d (replica, time-block) units "
                  "(%d replicas x %d blocks; SD of %d resamples times sqrt(n/(n-1)): %.3g) and a "
                  "jackknife over %d %s (%.3g)",
                  what.c_str(), U, u.replicas, U / std::max(u.replicas, 1), b.n_valid, se_units, G,
                  G == u.replicas ? "replicas" : "groups of replicas", se_replicas);
  } else {
    std::snprintf(buf, sizeof buf,
                  "%s; error: SD of %d bootstrap resamples of %d replicas, times sqrt(n/(n-1)) "
                  "(no time blocks kept: errors from few replicas are themselves uncertain)",
                  what.c_str(), b.n_valid, U);
  }
  o.method = buf;
  if (!b.note.empty()) o.method += " (" + b.note + ")";
  o.bootstrap = bootstrap_record(b);
  o.shape_error =
      ShapeErrorRecord{U, u.replicas, se_units,
                       std::isfinite(se_replicas) ? std::optional(se_replicas) : std::nullopt};
  return o;
}

// Counts of the units' histograms merged with multiplicities `mult`.
std::vector<double> merged_counts(const ShapeUnits& u, std::span<const int> mult) {
  std::vector<double> c;
  for (std::size_t i = 0; i < u.units.size(); ++i) {
    if (mult[i] == 0 || !u.units[i].histogram) continue;
    const auto& h = u.units[i].histogram->counts();
    if (c.empty()) c.assign(h.size(), 0.0);
    for (std::size_t j = 0; j < h.size(); ++j) c[j] += mult[i] * static_cast<double>(h[j]);
  }
  return c;
}

// The fitted alpha with its error over units.
Observable shape_alpha(const fitting::GennormFitResult& fit, const ShapeUnits& u, double lo,
                       double hi, const fitting::GennormFitOptions& base,
                       const AnalysisOptions& options, std::uint64_t seed) {
  const auto statistic = [&](std::span<const int> mult) {
    const auto c = merged_counts(u, mult);
    if (c.empty()) return double(NAN);
    fitting::GennormFitOptions fo = base;
    fo.compute_covariance = false;
    fo.alpha_start = fit.alpha;
    fo.sigma_start = fit.sigma;
    const auto f = fitting::fit_gennorm(fitting::HistogramView{c, lo, hi}, fo);
    return f.converged ? f.alpha : double(NAN);
  };
  return shape_observable(fit.alpha, fit.method, u, statistic, options, seed);
}

// The second Sonine coefficient a2 = K/3 - 1 of a component kurtosis K (docs/physics.md):
// a linear map, so value, errors and intervals are those of K mapped the same way. The method
// names how K's error was made (a bootstrap only when K had one).
Observable sonine_a2(const Observable& K, const std::string& kurtosis_key, std::size_t replicas) {
  const auto map = [](double x) { return x / 3.0 - 1.0; };
  Observable a;
  a.value = map(K.value);
  if (K.error) a.error = *K.error / 3.0;
  a.text = format::pdg_text(a.value, a.error.value_or(NAN), error_digits(replicas));
  a.method = "second Sonine coefficient a2 = K/3 - 1 with K = " + kurtosis_key +
             " (the finite-N-corrected component kurtosis; exact for an isotropic distribution, "
             "docs/physics.md); error = that of " +
             kurtosis_key + " / 3" +
             (K.bootstrap ? ", shape_error and bootstrap intervals mapped the same way" : "") +
             (K.error ? "" : " (no error: " + kurtosis_key + " has none)");
  if (K.bootstrap) {
    BootstrapRecord b = *K.bootstrap;
    for (Interval* i : {&b.interval_68, &b.interval_95, &b.percentile_68, &b.basic_68})
      *i = {map(i->lo), map(i->hi)};
    b.bias /= 3.0;
    a.bootstrap = b;
  }
  if (K.shape_error) {
    ShapeErrorRecord e = *K.shape_error;
    e.se_units /= 3.0;
    if (e.se_replicas) *e.se_replicas /= 3.0;
    a.shape_error = e;
  }
  return a;
}

void add_one(const Scene& scene, const std::string& name, bool omega,
             std::span<const ReplicaResult> all, const std::vector<int>& ok_index,
             const AnalysisOptions& options, Summary& summary) {
  const auto merged = merged_histogram(all, omega);
  if (!merged || merged->in_range() == 0) return;
  const auto counts = as_doubles(*merged);
  const fitting::HistogramView view{counts, merged->lo(), merged->hi()};
  fitting::GennormFitOptions base;
  base.stop = options.interrupt;
  fitting::PaperFitOptions paper_options;
  paper_options.stop = options.interrupt;
  std::string window;
  if (options.fit_window) {
    base.x_min = paper_options.x_min = options.fit_window->first;
    base.x_max = paper_options.x_max = options.fit_window->second;
    window = "; fit window x/σ in [" + std::to_string(options.fit_window->first) + ", " +
             std::to_string(options.fit_window->second) + "]";
  }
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
  // A fit that converged on nothing to fit: the counts in fewer than 3 bins (observe.range far
  // wider than the distribution, or N = 2), alpha ended on its bound, or no covariance. Its
  // alpha is not a measurement: no error is quoted (a bootstrap of the same few bins would
  // give a spread of ~1e-15 and 15 digits), and the record says it failed.
  std::size_t occupied = 0;
  for (double c : counts) occupied += c > 0;
  const std::string degenerate =
      occupied < 3         ? "the counts fill " + std::to_string(occupied) + " bin(s) of the range"
      : fit.at_bound       ? std::string("a parameter ended on its bound")
      : !fit.covariance_ok ? std::string("no covariance (the likelihood is flat)")
                           : std::string();
  if (!degenerate.empty()) {
    Observable o;
    o.value = fit.alpha;
    o.text = "fit failed: " + degenerate + " (no error)";
    o.method = fit.method + "; failed: " + degenerate + window;
    obs[key] = o;
    fits.fit.converged = false;
    fits.fit.message = "failed: " + degenerate + " (" + fit.message + ")";
  }

  const auto units = shape_units(all, ok_index, omega);
  const bool resample = units.units.size() >= 2 && options.bootstrap_resamples > 0;
  if (degenerate.empty()) {
    Observable alpha;
    if (resample) {
      alpha = shape_alpha(fit, units, merged->lo(), merged->hi(), base, options,
                          summary.seed * 2 + omega);
    } else {
      alpha.value = fit.alpha;
      alpha.error = fit.alpha_error;
      alpha.text = format::pdg_text(fit.alpha, fit.alpha_error, 1);
      alpha.method = fit.method +
                     "; error from the likelihood Hessian (fewer than 2 replicas: no bootstrap, "
                     "samples within a replica are correlated, so this error is too small)";
    }
    // The paper's least squares as the method asked for: its alpha with the same errors.
    if (options.fit_method == FitMethod::least_squares) {
      const auto ls = fitting::fit_paper_least_squares(view, paper_options);
      if (ls.converged && resample) {
        const double lo = merged->lo(), hi = merged->hi();
        const auto statistic = [&](std::span<const int> mult) {
          const auto c = merged_counts(units, mult);
          if (c.empty()) return double(NAN);
          const auto f =
              fitting::fit_paper_least_squares(fitting::HistogramView{c, lo, hi}, paper_options);
          return f.converged ? f.alpha : double(NAN);
        };
        alpha = shape_observable(ls.alpha, ls.method + " (--fit-method least-squares; biased)",
                                 units, statistic, options, summary.seed * 2 + omega);
      } else if (ls.converged) {
        alpha = make_observable(ls.alpha, ls.alpha_error, ok_index.size(),
                                ls.method + "; error from the fit covariance");
      }
    }
    // The range alpha was fitted over, named in its method.
    if (window.empty()) {
      char r[96];
      std::snprintf(r, sizeof r, "; fitted over |x| <= %.3g sigma (the full histogram)",
                    std::max(std::abs(fit.range_lo), std::abs(fit.range_hi)));
      alpha.method += r;
    } else {
      alpha.method += window;
    }
    // Fit-range systematic: alpha is set mostly by the tails. The windows run from the core
    // out to the full range.
    if (stopped()) return;
    const auto sys = fitting::alpha_vs_fit_range(view, fitting::fit_range_windows(view), base);
    for (const auto& p : sys.points)
      fits.alpha_vs_range.push_back({p.x_max, p.alpha, p.alpha_error, p.converged});
    alpha.systematic_fit_range = sys.spread;
    if (alpha.error && sys.n_converged >= 2) {
      const auto t = text_with_systematic(alpha.value, *alpha.error, sys.spread,
                                          error_digits(ok_index.size()));
      if (!t.empty()) alpha.text_with_systematic = t;
    }
    obs[key] = alpha;

    // The paper's fit (A, B, alpha free, least squares): kept for comparison, biased.
    const auto paper = fitting::fit_paper_least_squares(view, paper_options);
    if (paper.converged) {
      obs[key + "_paper_fit"] = make_observable(
          paper.alpha, paper.alpha_error, ok_index.size(),
          paper.method + "; error from the fit covariance; biased (see docs/statistics.md)");
    }
    fits.paper = PaperFitRecord{paper.A,   paper.B,         paper.alpha, paper.chi2,
                                paper.ndf, paper.converged, paper.method};
    if (options.toys > 0) {
      // The counts of snapshots a few collisions apart are correlated, hence over-dispersed:
      // toys of independent samples would scatter less than the data (an exact Maxwellian
      // rejected at chi2/ndf < 1). The toys take the dispersion measured over the units.
      std::vector<std::vector<double>> unit_counts;
      for (const auto& u : units.units) {
        if (!u.histogram) {
          unit_counts.clear();
          break;
        }
        unit_counts.push_back(as_doubles(*u.histogram));
      }
      const double phi = fitting::count_dispersion(view, unit_counts, fit, base);
      const auto g =
          fitting::toy_goodness_of_fit(view, fit, base, options.toys, summary.seed + 7, 0, phi);
      fits.fit.p_value_toys = g.p_value;
      fits.fit.toys = g.n_valid;
      fits.fit.toys_dispersion = g.dispersion;
    }
  }  // degenerate.empty()

  // Kurtosis of the scaled component, merged over replicas and freed of the finite-N bias of
  // the per-snapshot scaling; error over the same units.
  stats::Moments merged_m;
  for (int i : ok_index) merged_m.merge(omega ? all[i].omega_scaled : all[i].v_scaled);
  // Components per particle pooled: omega_z and (v_x, v_y) in 2D, three of each in 3D.
  const int N = scene.model.N, components = scene.model.dimension == 3 ? 3 : omega ? 1 : 2;
  // mu6 of the correction from the same moments (M6), so that a resample corrects with its
  // own mu6: a fixed one would leave its scatter out of the error.
  const auto unbiased = [&](const stats::Moments& m) {
    return unbiased_snapshot_kurtosis(m.kurtosis(), m.standardized_sixth(), N, components);
  };
  const double K = unbiased(merged_m);
  char corr[600];
  std::snprintf(corr, sizeof corr,
                "kurtosis of (x - <x>)/sigma per snapshot, moments merged over replicas, minus "
                "its O(1/N) bias from the per-snapshot scaling, (6 - 2K)/N + (3K^2 - K - "
                "2 mu6)/(%dN) at N = %d, mu6 from the merged moments (raw %.4g, times "
                "(k+2)(k+4)/k^2), raw K %.6g; exact for a Gaussian to O(1/N^2))",
                components, N, merged_m.standardized_sixth(), merged_m.kurtosis());
  const std::string what = corr;
  Observable kurtosis;
  if (resample) {
    const auto statistic = [&](std::span<const int> mult) {
      stats::Moments m;
      for (std::size_t i = 0; i < units.units.size(); ++i)
        for (int k = 0; k < mult[i]; ++k) m.merge(*units.units[i].moments);
      return unbiased(m);
    };
    if (stopped()) return;
    kurtosis = shape_observable(K, what, units, statistic, options, summary.seed * 2 + omega + 11);
  } else {
    std::vector<double> per;
    for (int i : ok_index) per.push_back(unbiased(omega ? all[i].omega_scaled : all[i].v_scaled));
    const auto se = stats::replica_mean_se(per);
    kurtosis = make_observable(K, se.available ? se.se : NAN, ok_index.size(),
                               what + "; error from the spread of replica kurtoses");
  }
  kurtosis.alpha_from_kurtosis = fitting::alpha_from_kurtosis(K);
  obs["kurtosis_" + name] = kurtosis;
  obs["a2_" + name] = sonine_a2(kurtosis, "kurtosis_" + name, ok_index.size());

  // a3 = K - 2 - mu6/15 from the merged sixth moment, K and mu6 both freed of the finite-N
  // bias (mu8 for the mu6 correction from the histogram: a resample's own); error over the
  // same units.
  const double mu8 = standardized_eighth_moment(*merged);
  const auto a3_of = [&](const stats::Moments& m, double mu8) {
    const double raw6 = m.standardized_sixth();
    const double k = unbiased_snapshot_kurtosis(m.kurtosis(), raw6, N, components);
    return sonine_a3(k, unbiased_snapshot_sixth(raw6, k, mu8, N, components));
  };
  const double a3 = a3_of(merged_m, mu8);
  char a3what[600];
  std::snprintf(
      a3what, sizeof a3what,
      "third Sonine coefficient a3 = 1 + 3 a2 - mu6/15 = K - 2 - mu6/15 of the component "
      "distribution (docs/physics.md), K and mu6 = <x^6>/<x^2>^3 from the merged moments of "
      "(x - <x>)/sigma per snapshot, each minus its O(1/N) bias from the per-snapshot scaling "
      "(docs/statistics.md; mu6: (15K - 3 mu6)/N + (6K mu6 - 3 mu6 - 3 mu8)/(%dN) at N = %d, "
      "mu8 from the histogram, raw %.4g; exact for a Gaussian to O(1/N^2)); raw mu6 %.6g",
      components, N, mu8, merged_m.standardized_sixth());
  Observable a3o;
  if (resample) {
    const auto statistic = [&](std::span<const int> mult) {
      stats::Moments m;
      for (std::size_t i = 0; i < units.units.size(); ++i)
        for (int k = 0; k < mult[i]; ++k) m.merge(*units.units[i].moments);
      const auto c = merged_counts(units, mult);
      const double mu8_resample =
          c.empty() ? mu8 : standardized_eighth_moment(c, merged->lo(), merged->hi());
      return a3_of(m, std::isfinite(mu8_resample) ? mu8_resample : mu8);
    };
    if (stopped()) return;
    a3o = shape_observable(a3, a3what, units, statistic, options, summary.seed * 2 + omega + 23);
  } else {
    std::vector<double> per;
    for (int i : ok_index) per.push_back(a3_of(omega ? all[i].omega_scaled : all[i].v_scaled, mu8));
    const auto se = stats::replica_mean_se(per);
    a3o = make_observable(a3, se.available ? se.se : NAN, ok_index.size(),
                          std::string(a3what) + "; error from the spread of replica values");
  }
  obs["a3_" + name] = a3o;
}

}  // namespace

double standardized_sixth_moment(const stats::Histogram& h) {
  double n = 0, m2 = 0, m6 = 0;
  for (std::size_t i = 0; i < h.bins(); ++i) {
    const double c = static_cast<double>(h.count(i)), x2 = h.bin_center(i) * h.bin_center(i);
    n += c, m2 += c * x2, m6 += c * x2 * x2 * x2;
  }
  if (!(n > 0 && m2 > 0)) return NAN;
  m2 /= n;
  return m6 / n / (m2 * m2 * m2);
}

double standardized_eighth_moment(std::span<const double> counts, double lo, double hi) {
  double n = 0, m2 = 0, m8 = 0;
  const double w = (hi - lo) / static_cast<double>(counts.size());
  for (std::size_t i = 0; i < counts.size(); ++i) {
    const double x = lo + (static_cast<double>(i) + 0.5) * w, x2 = x * x, c = counts[i];
    n += c, m2 += c * x2, m8 += c * (x2 * x2) * (x2 * x2);
  }
  if (!(n > 0 && m2 > 0)) return NAN;
  m2 /= n;
  return m8 / n / ((m2 * m2) * (m2 * m2));
}

double standardized_eighth_moment(const stats::Histogram& h) {
  return standardized_eighth_moment(as_doubles(h), h.lo(), h.hi());
}

double snapshot_sixth_bias(double K, double mu6, double mu8, int N, int components) {
  return (15.0 * K - 3.0 * mu6) / N +
         (6.0 * K * mu6 - 3.0 * mu6 - 3.0 * mu8) / (components * double(N));
}

double unbiased_snapshot_sixth(double raw, double K, double mu8_raw, int N, int components) {
  if (N < 2 || components < 1 || !std::isfinite(raw) || !std::isfinite(K)) return raw;
  const double k = components * (N - 1.0);
  // Without mu8: the exact Gaussian factor of mu6.
  if (!std::isfinite(mu8_raw)) return raw * (k + 2) * (k + 4) / (k * k);
  const double mu8 = mu8_raw * (k + 2) * (k + 4) * (k + 6) / (k * k * k);
  double mu6 = raw;
  for (int i = 0; i < 6; ++i) mu6 = raw - snapshot_sixth_bias(K, mu6, mu8, N, components);
  return mu6;
}

double sonine_a3(double K, double mu6) {
  return K - 2.0 - mu6 / 15.0;
}

double snapshot_kurtosis_bias(double K, double mu6, int N, int components) {
  return (6.0 - 2.0 * K) / N + (3.0 * K * K - K - 2.0 * mu6) / (components * double(N));
}

double unbiased_snapshot_kurtosis(double raw, double mu6_raw, int N, int components) {
  if (N < 2 || components < 1 || !std::isfinite(raw)) return raw;
  if (!std::isfinite(mu6_raw)) return raw * finite_n_kurtosis_factor(N, components);
  // μ6 of snapshot-scaled values is itself low, by k²/((k+2)(k+4)) for a Gaussian (the sphere
  // of finite_n_kurtosis_factor); left in, it would err by ~45/N² here.
  const double k = components * (N - 1.0);
  const double mu6 = mu6_raw * (k + 2) * (k + 4) / (k * k);
  // The bias is a function of the true K: a few fixed-point steps (converged to 1e-12).
  double K = raw;
  for (int i = 0; i < 4; ++i) K = raw - snapshot_kurtosis_bias(K, mu6, N, components);
  return K;
}

double finite_n_kurtosis_factor(int N, int components) {
  if (N < 2 || components < 1) return 1.0;
  const double k = static_cast<double>(components) * (N - 1.0);
  return (k + 2.0) / k;
}

void add_distribution_fits(const Scene& scene, std::span<const ReplicaResult> results,
                           const AnalysisOptions& options, Summary& summary) {
  std::vector<int> ok_index;
  for (std::size_t i = 0; i < results.size(); ++i)
    if (results[i].ok() && results[i].series.size() >= 2) ok_index.push_back(static_cast<int>(i));
  if (scene.observe.hist_omega && scene.model.has_rotation())
    add_one(scene, "omega", true, results, ok_index, options, summary);
  if (scene.observe.hist_v) add_one(scene, "v", false, results, ok_index, options, summary);
}

}  // namespace roughgas::analysis
