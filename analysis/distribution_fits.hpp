#pragma once
// alpha_omega and alpha_v: generalized-normal fits of the merged histograms, bootstrapped over
// replicas, plus the paper's least-squares fit, the fit-range systematic, the kurtosis and a
// toy Monte Carlo goodness of fit.
#include <span>

#include "analysis/summarize.hpp"

namespace roughgas::analysis {

// Each snapshot is scaled by its own mean and σ (per component, σ pooled over the `components`
// components of N particles), so the pooled kurtosis K = 〈x⁴〉 of the scaled values is the mean
// of per-snapshot sample kurtoses, biased low at finite N. For a Gaussian, or for any
// distribution uniform on the energy-momentum shell (an elastic gas), the scaled vector lies on
// a sphere in k = components (N − 1) dimensions and E[K] = 3 k / (k + 2) exactly
// (docs/statistics.md). This returns (k + 2)/k, the factor that makes K unbiased there;
// 1 when N < 2.
double finite_n_kurtosis_factor(int N, int components);

// Adds the fits of the distributions the scene asked for to summary.observables and
// summary.fits. `results` are all replicas, failed ones included (they are skipped).
void add_distribution_fits(const Scene& scene, std::span<const ReplicaResult> results,
                           const AnalysisOptions& options, Summary& summary);

}  // namespace roughgas::analysis
