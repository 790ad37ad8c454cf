#pragma once
// From replica results to the numbers a user sees: ensemble means with errors (replica spread
// and within-replica blocking, the larger one used), the steady-state verdict, distribution
// fits with bootstrap over replicas, and the mean-field reference for the scene.
#include <atomic>
#include <functional>
#include <optional>
#include <span>
#include <string_view>

#include "analysis/summary.hpp"
#include "ensemble/replica.hpp"
#include "scene/scene.hpp"
#include "stats/histogram.hpp"

namespace roughgas::analysis {

struct AnalysisOptions {
  int bootstrap_resamples = 1999;
  int threads = 1;
  int toys = 100;  // toy Monte Carlo sets for the goodness-of-fit p-value
  // Set (e.g. by SIGINT/SIGTERM): the fits and the bootstrap stop at their next step, and the
  // summary is incomplete; the caller must not present it.
  const std::atomic<bool>* interrupt = nullptr;
  // The analysis' progress: a step ("bootstrap", "toys") with items done and the most that
  // may run, from the calling thread, every few hundred ms. Empty: none.
  std::function<void(std::string_view step, int done, int total)> progress;
  // The fits of alpha_omega and alpha_v: only bins of x/σ within fit_window (empty: every bin),
  // by fit_method (`roughgas report DIR --fit-range A:B --fit-method M`).
  std::optional<std::pair<double, double>> fit_window;
  FitMethod fit_method = FitMethod::likelihood;
};

// The mean-field theory of a scene: the only place that turns a scene into theory.
Theory theory_for(const Scene& scene);

// The Summary of replicas `results` (in replica order; a shard holds a contiguous range) of
// `scene`. Cost is left for the caller, who measured it.
Summary summarize(const Scene& scene, std::span<const ReplicaResult> results,
                  const AnalysisOptions& options);

// Merged histogram of one quantity ("omega" or "v") over the successful replicas, each taken
// `weights[i]` times (empty: once), in replica order.
std::optional<stats::Histogram> merged_histogram(std::span<const ReplicaResult> results, bool omega,
                                                 std::span<const int> weights = {});

}  // namespace roughgas::analysis
