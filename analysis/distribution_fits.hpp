#pragma once
// alpha_omega and alpha_v: generalized-normal fits of the merged histograms, bootstrapped over
// replicas, plus the paper's least-squares fit, the fit-range systematic, the kurtosis and a
// toy Monte Carlo goodness of fit.
#include <span>

#include "analysis/summarize.hpp"

namespace roughgas::analysis {

// Adds the fits of the distributions the scene asked for to summary.observables and
// summary.fits. `results` are all replicas, failed ones included (they are skipped).
void add_distribution_fits(const Scene& scene, std::span<const ReplicaResult> results,
                           const AnalysisOptions& options, Summary& summary);

}  // namespace roughgas::analysis
