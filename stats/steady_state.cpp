#include "stats/steady_state.hpp"

#include "format/value_error.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <boost/math/distributions/students_t.hpp>

#include "stats/moments.hpp"

namespace roughgas::stats {
namespace {

// Student-t quantile with the same two-sided tail probability as `sigma` Gaussian σ.
double threshold(double sigma, double dof) {
  if (!(dof < 1e6)) return sigma;  // also NaN/inf dof: Gaussian limit
  dof = std::max(dof, 1.0);
  const double p_two = std::erfc(sigma / std::sqrt(2.0));
  boost::math::students_t t(dof);
  return boost::math::quantile(boost::math::complement(t, p_two / 2.0));
}

bool within(double x, double err, double k) {
  if (!std::isfinite(x) || !std::isfinite(err)) return false;
  if (err == 0.0) return x == 0.0;  // e.g. a constant series
  return std::abs(x) < k * err;
}

// Least-squares slope on t = 0 … n−1, times n: the change over the sampled span.
double trend_over_span(std::span<const double> y, double ybar, double* sxx_out = nullptr) {
  const std::size_t n = y.size();
  const double tbar = 0.5 * static_cast<double>(n - 1);
  double sxy = 0.0, sxx = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const double dt = static_cast<double>(i) - tbar;
    sxy += dt * (y[i] - ybar);
    sxx += dt * dt;
  }
  if (sxx_out) *sxx_out = sxx;
  return sxx > 0.0 ? sxy / sxx * static_cast<double>(n) : 0.0;
}

std::string sigma_text(double k, double sigma, double dof) {
  char buf[96];
  if (std::abs(k - sigma) < 0.05)
    std::snprintf(buf, sizeof buf, "%gσ", sigma);
  else
    std::snprintf(buf, sizeof buf, "%gσ (Student-t threshold %.2g at %.0f dof)", sigma, k, dof);
  return buf;
}

// "drift between halves -0.3(1.1)% of mean" (or absolute when the mean is ~0).
std::string change_text(double x, double err, double mean) {
  if (std::isfinite(mean) && mean != 0.0 && std::abs(err) < std::abs(mean))
    return format::pdg_text(100.0 * x / std::abs(mean), 100.0 * err / std::abs(mean)) + "% of mean";
  return format::pdg_text(x, err);
}

void finish(SteadyStateCheck& c, std::string_view name, const SteadyStateOptions& opts,
            const std::string& source) {
  c.halves_ok = within(c.drift, c.drift_error, c.drift_threshold);
  c.trend_ok = !opts.trend_test || within(c.trend, c.trend_error, c.trend_threshold);
  c.reached = c.halves_ok && c.trend_ok;
  std::string d(name);
  d += " drift between halves " + change_text(c.drift, c.drift_error, c.mean) + ": " +
       (c.halves_ok ? "within " : "beyond ") + sigma_text(c.drift_threshold, opts.sigma, c.dof);
  if (opts.trend_test)
    d += "; linear trend over span " + change_text(c.trend, c.trend_error, c.mean) + ": " +
         (c.trend_ok ? "within " : "beyond ") + sigma_text(c.trend_threshold, opts.sigma, c.dof);
  d += " (" + source + ")";
  c.detail = std::move(d);
}

}  // namespace

SteadyStateCheck check_steady_state(std::span<const double> series, std::string_view name,
                                    const SteadyStateOptions& opts) {
  SteadyStateCheck c;
  const std::size_t n = series.size();
  if (n < 4) {
    c.detail = std::string(name) + ": too few samples for a steady-state check";
    return c;
  }
  Moments m;
  for (double v : series) m.add(v);
  c.mean = m.mean();
  const std::size_t h = n / 2;
  const auto first = series.first(h), second = series.subspan(h);
  Moments m1;
  for (double v : first) m1.add(v);
  // The noise level comes from the second half only: an uncut transient sits in the first
  // half, and blocking it would count the transient as apparent correlation, inflate the
  // error and hide the transient. Under the hypothesis being tested (stationarity) both
  // halves share the second half's τσ², so the test is still valid.
  const BlockingResult b2 = blocking_analysis(second, opts.blocking);
  const double n1 = static_cast<double>(first.size()), n2 = static_cast<double>(second.size());
  const double noise = b2.se * b2.se * n2;  // ≈ τ_int σ², per sample
  const double dof = std::max(1.0, static_cast<double>(b2.blocks) - 1.0);
  c.drift = b2.mean - m1.mean();
  c.drift_error = std::sqrt(noise / n1 + noise / n2);
  c.dof = dof;
  c.drift_threshold = threshold(opts.sigma, dof);
  if (opts.trend_test) {
    // For correlated noise Var(slope) ≈ τσ²/Sxx (regressor slowly varying on the scale τ).
    double sxx = 0.0;
    c.trend = trend_over_span(series, c.mean, &sxx);
    c.trend_error = std::sqrt(noise / sxx) * static_cast<double>(n);
    c.trend_threshold = c.drift_threshold;
  }
  std::string source = "errors from blocking the second half, " + std::to_string(n) + " samples";
  if (!b2.reliable) source += "; that blocking is unreliable (" + b2.note + ")";
  finish(c, name, opts, source);
  c.conclusive = b2.blocks >= 8 && n2 >= 20.0 * b2.tau_int;
  if (!c.conclusive) {
    c.reached = false;
    c.detail += ": too short to decide (" + std::to_string(b2.blocks) + " blocks, second half " +
                std::to_string(static_cast<long>(n2 / b2.tau_int)) + " correlation times)";
  }
  return c;
}

std::vector<double> cycle_means(std::span<const double> series, std::size_t per_cycle) {
  if (per_cycle <= 1) return {series.begin(), series.end()};
  std::vector<double> out;
  out.reserve(series.size() / per_cycle);
  for (std::size_t j = 0; (j + 1) * per_cycle <= series.size(); ++j) {
    double sum = 0.0;
    for (std::size_t i = j * per_cycle; i < (j + 1) * per_cycle; ++i) sum += series[i];
    out.push_back(sum / static_cast<double>(per_cycle));
  }
  return out;
}

double student_threshold(double sigma, double dof) {
  return threshold(sigma, dof);
}

HalvesSummary summarize_halves(std::span<const double> series) {
  HalvesSummary s;
  s.n = series.size();
  if (s.n == 0) return s;
  const std::size_t h = s.n / 2;
  Moments all, first, second;
  for (std::size_t i = 0; i < s.n; ++i) {
    all.add(series[i]);
    (i < h ? first : second).add(series[i]);
  }
  s.mean = all.mean();
  s.first_mean = h > 0 ? first.mean() : s.mean;
  s.second_mean = second.mean();
  if (s.n >= 3) s.trend = trend_over_span(series, s.mean);
  return s;
}

SteadyStateCheck pooled_steady_state(std::span<const HalvesSummary> replicas, std::string_view name,
                                     const SteadyStateOptions& opts) {
  SteadyStateCheck c;
  const std::size_t r = replicas.size();
  if (r < 2) {
    c.detail = std::string(name) + ": pooled steady-state check needs >= 2 replicas";
    return c;
  }
  Moments mean, drift, trend;  // fixed (replica) order
  for (const HalvesSummary& s : replicas) {
    mean.add(s.mean);
    drift.add(s.second_mean - s.first_mean);
    trend.add(s.trend);
  }
  c.mean = mean.mean();
  c.drift = drift.mean();
  c.drift_error = drift.standard_error();
  c.trend = trend.mean();
  c.trend_error = trend.standard_error();
  const double dof = static_cast<double>(r - 1);
  c.dof = dof;
  c.drift_threshold = threshold(opts.sigma, dof);
  c.trend_threshold = opts.trend_test ? threshold(opts.sigma, dof) : 0.0;
  if (!opts.trend_test) c.trend = c.trend_error = 0.0;
  finish(c, name, opts, "spread of " + std::to_string(r) + " replicas");
  c.conclusive = true;
  return c;
}

SteadyStateCheck pooled_steady_state(std::span<const std::vector<double>> replica_series,
                                     std::string_view name, const SteadyStateOptions& opts) {
  if (replica_series.size() < kMinPooledReplicas) {
    std::vector<SteadyStateCheck> checks;
    std::string details;
    for (std::size_t k = 0; k < replica_series.size(); ++k) {
      checks.push_back(check_steady_state(replica_series[k], name, opts));
      details += (k ? "; replica " : "replica ") + std::to_string(k) + ": " + checks.back().detail;
    }
    if (checks.empty()) return {};
    // A replica that fails decides; otherwise one that cannot decide; otherwise all passed.
    const auto failed = std::find_if(checks.begin(), checks.end(),
                                     [](const auto& c) { return c.conclusive && !c.reached; });
    const auto open =
        std::find_if(checks.begin(), checks.end(), [](const auto& c) { return !c.conclusive; });
    SteadyStateCheck out = failed != checks.end() ? *failed
                           : open != checks.end() ? *open
                                                  : checks.front();
    out.detail = details + " (fewer than " + std::to_string(kMinPooledReplicas) +
                 " replicas: each tested on its own blocked series)";
    return out;
  }
  std::vector<HalvesSummary> s;
  s.reserve(replica_series.size());
  for (const auto& v : replica_series) s.push_back(summarize_halves(v));
  return pooled_steady_state(std::span<const HalvesSummary>(s), name, opts);
}

Verdict verdict_of(const SteadyStateCheck& c) {
  if (!c.conclusive) return Verdict::inconclusive;
  return c.reached ? Verdict::reached : Verdict::not_reached;
}

const char* verdict_text(Verdict v) {
  switch (v) {
    case Verdict::reached:
      return "reached";
    case Verdict::equilibrium:
      return "equilibrium: no drift";
    case Verdict::not_reached:
      return "not reached";
    case Verdict::inconclusive:
      return "inconclusive";
  }
  return "inconclusive";
}

std::optional<Verdict> verdict_from_text(std::string_view text) {
  for (const Verdict v :
       {Verdict::reached, Verdict::equilibrium, Verdict::inconclusive, Verdict::not_reached})
    if (text == verdict_text(v)) return v;
  return std::nullopt;
}

}  // namespace roughgas::stats
