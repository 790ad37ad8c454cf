#pragma once
// From replica results to the numbers a user sees: ensemble means with errors (replica spread
// and within-replica blocking, the larger one used), steady-state verdict, distribution fits
// with bootstrap over replicas, and the mean-field reference. Produces summary.json's content.
#include <cstdint>
#include <nlohmann/json.hpp>
#include <vector>

#include "ensemble/replica.hpp"
#include "scene/scene.hpp"

namespace roughgas::app {

struct AnalysisOptions {
  int bootstrap_resamples = 1999;
  int threads = 1;
  int toys = 100;  // toy Monte Carlo sets for the goodness-of-fit p-value
};

struct Cost {
  double wall_s = 0, cpu_s = 0;
  std::uint64_t collisions = 0;
};

// Mean-field prediction as the `roughgas theory` JSON (coefficients, steady_state, cooling).
nlohmann::json theory_json(const Scene& scene);

// summary.json (DESIGN.md contract plus extras). `first`/`last` give the replica range.
nlohmann::json summarize(const Scene& scene, const nlohmann::json& resolved_scene,
                         const std::vector<ReplicaResult>& results, int first, int last,
                         const Cost& cost, const AnalysisOptions& options);

// Merged histogram of one quantity ("omega" or "v") over replicas with the given
// multiplicities (empty = each once), in replica order.
std::optional<stats::Histogram> merged_histogram(const std::vector<ReplicaResult>& results,
                                                 bool omega, std::span<const int> weights = {});

}  // namespace roughgas::app
