#pragma once
// alpha_omega and alpha_v: generalized-normal fits of the merged histograms, bootstrapped over
// replicas, plus the paper's least-squares fit, the fit-range systematic, the kurtosis and a
// toy Monte Carlo goodness of fit. Adds them to summary["observables"] and summary["fits"].
#include <nlohmann/json.hpp>
#include <vector>

#include "analysis/summarize.hpp"

namespace roughgas::app {

void add_distribution_observables(const Scene& scene, const std::vector<ReplicaResult>& results,
                                  std::size_t ok_replicas, const AnalysisOptions& options,
                                  nlohmann::json& summary);

}  // namespace roughgas::app
