#pragma once
// Steady-state checks on time series sampled at equal time intervals over the sampled span
// (i.e. after the equilibration cut).
//
// Two tests, both must pass:
//  - halves: drift = mean(second half) − mean(first half) against its error;
//  - trend: least-squares slope × span (the change over the span) against its error.
// The trend test is the more powerful one for a slow linear drift; the halves test does not
// assume a shape. Threshold: "3σ", i.e. the two-sided Gaussian tail probability
// p = 0.27 % per test. Errors estimated from few blocks (or few replicas) are themselves
// uncertain, so the threshold is the Student-t quantile with the same p for their degrees
// of freedom (3.0 for many, ≈ 3.6 for 15, ≈ 5.5 for 5); false alarms then stay near p
// instead of growing as the error estimate gets noisier.
//
// Per-replica tests at 3σ over many replicas fail somewhere by chance; the ensemble verdict
// should come from pooled_steady_state(), which compares the replica-averaged halves with an
// error from the spread between replicas (the independent units).
#include <cstddef>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "stats/blocking.hpp"

namespace roughgas::stats {

struct SteadyStateOptions {
  double sigma = 3.0;      // threshold in Gaussian σ; converted to p and then to Student t
  bool trend_test = true;  // also require the linear-trend test to pass
  BlockingOptions blocking{};
};

struct SteadyStateCheck {
  bool reached = false;
  double mean = 0.0;         // mean over the whole span (per-replica mean for pooled checks)
  double drift = 0.0;        // m2 − m1
  double drift_error = 0.0;  // sqrt(τσ²/n1 + τσ²/n2), or the replica spread for pooled checks
  double drift_threshold = 0.0;  // |drift| < drift_threshold · drift_error passes
  double trend = 0.0;            // fitted slope × span (span = number of samples)
  double trend_error = 0.0;
  double trend_threshold = 0.0;
  double dof = 0.0;  // degrees of freedom of the error estimate (sets the thresholds)
  bool halves_ok = false;
  bool trend_ok = false;  // true when the trend test is disabled
  // False when the data cannot decide: a single series too short for its own error (fewer
  // than 8 blocks at the chosen blocking level, or shorter than 20 correlation times), or too
  // few samples at all. Then `reached` is false and the verdict is "inconclusive".
  bool conclusive = false;
  std::string detail;  // e.g. "T_rot drift between halves -0.3(1.1)% of mean: within 3σ"
};

// The ensemble verdict: reached, equilibrium (an undriven elastic gas whose tests find no
// drift: a steady state that is an equilibrium), inconclusive (the data cannot decide) or not
// reached, in increasing severity: several tests combine to the most severe.
enum class Verdict { reached, equilibrium, inconclusive, not_reached };
Verdict verdict_of(const SteadyStateCheck& c);
// "reached", "equilibrium: no drift", "not reached", "inconclusive"
const char* verdict_text(Verdict v);
// The verdict of a text verdict_text gives; empty for any other text.
std::optional<Verdict> verdict_from_text(std::string_view text);

// Single series: both tests take the noise level τσ² from blocking the second half (an uncut
// transient in the first half would otherwise inflate its own error and hide itself); the
// Student-t degrees of freedom are that level's blocks − 1.
SteadyStateCheck check_steady_state(std::span<const double> series, std::string_view name,
                                    const SteadyStateOptions& opts = {});

// The Student-t quantile with the two-sided tail probability of `sigma` Gaussian σ at `dof`
// degrees of freedom (the thresholds of the tests above).
double student_threshold(double sigma, double dof);

// A periodically driven gas sampled m times per kick period draws the sawtooth between kicks
// into its series: a least-squares slope through whole periods of a sawtooth is not zero (the
// drop inside each period leans the line), and with every replica kicked at the same instants
// the replica spread cannot hide it. The tests therefore run on means over whole periods:
// element j is the mean of samples [j m, (j + 1) m); an incomplete last period is dropped.
// m <= 1 returns the series unchanged.
std::vector<double> cycle_means(std::span<const double> series, std::size_t per_cycle);

// Per-replica numbers the pooled check needs; cheap to compute inside a replica and to send.
struct HalvesSummary {
  std::size_t n = 0;
  double mean = 0.0;
  double first_mean = 0.0;   // samples [0, n/2)
  double second_mean = 0.0;  // samples [n/2, n)
  double trend = 0.0;        // least-squares slope × n
};
HalvesSummary summarize_halves(std::span<const double> series);

// Ensemble verdict: drift = ⟨m2 − m1⟩ over replicas, error = SD(m2 − m1)/√R (the paired
// difference keeps the within-replica correlation of the halves); same for the trend.
// Threshold: Student t with R − 1 degrees of freedom. Needs R >= 2 (else reached = false and
// the detail says why); replicas are combined in the order given.
SteadyStateCheck pooled_steady_state(std::span<const HalvesSummary> replicas, std::string_view name,
                                     const SteadyStateOptions& opts = {});
// The ensemble check of replica series. From kMinPooledReplicas replicas on: the pooled check
// above. With fewer, the replica spread has too few degrees of freedom to fail (2 replicas:
// a 3σ threshold of 235σ), so each replica's own blocked series is tested instead
// (check_steady_state): one that fails makes the ensemble not reached, one that cannot decide
// makes it inconclusive.
inline constexpr std::size_t kMinPooledReplicas = 4;
SteadyStateCheck pooled_steady_state(std::span<const std::vector<double>> replica_series,
                                     std::string_view name, const SteadyStateOptions& opts = {});

}  // namespace roughgas::stats
