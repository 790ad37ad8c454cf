#pragma once
// alpha_omega and alpha_v: generalized-normal fits of the merged histograms, bootstrapped over
// replicas, plus the paper's least-squares fit, the fit-range systematic, the kurtosis and a
// toy Monte Carlo goodness of fit.
#include <span>

#include "analysis/summarize.hpp"
#include "stats/histogram.hpp"

namespace roughgas::analysis {

// Each snapshot is scaled by its own mean and σ (per component, σ pooled over the `components`
// components of N particles), so the pooled kurtosis K = 〈x⁴〉 of the scaled values is the mean
// of per-snapshot sample kurtoses, biased low at finite N. For a Gaussian, or for any
// distribution uniform on the energy-momentum shell (an elastic gas), the scaled vector lies on
// a sphere in k = components (N − 1) dimensions and E[K] = 3 k / (k + 2) exactly
// (docs/statistics.md). This returns (k + 2)/k, the factor that makes K unbiased there;
// 1 when N < 2.
double finite_n_kurtosis_factor(int N, int components);

// For any symmetric distribution the same bias to O(1/N), from the delta method for the ratio
// m4/m2² with means removed per component (docs/statistics.md): E[K_raw] = K + b with
// b = (6 − 2K)/N + (3K² − K − 2μ6)/(components N), μ6 the standardized sixth moment (Gaussian:
// b = −3/N for components = 2, −6/N for 1, as the exact factor to O(1/N)).
double snapshot_kurtosis_bias(double K, double mu6, int N, int components);
// K with that bias removed (solved for the true K). mu6_raw is that of the snapshot-scaled
// values, corrected inside by its own Gaussian factor (k+2)(k+4)/k², k = components (N − 1);
// without it (NaN) the Gaussian factor of K.
double unbiased_snapshot_kurtosis(double raw, double mu6_raw, int N, int components);
// ⟨x⁶⟩/⟨x²⟩³ of a histogram's counts at bin centres (NaN when empty).
double standardized_sixth_moment(const stats::Histogram& h);
// ⟨x⁸⟩/⟨x²⟩⁴ likewise (of a histogram, or of counts of equal bins over [lo, hi]).
double standardized_eighth_moment(const stats::Histogram& h);
double standardized_eighth_moment(std::span<const double> counts, double lo, double hi);

// The same delta method for μ6 = m6/m2³ (docs/statistics.md): E[μ6_raw] = μ6 + b with
// b = (15K − 3μ6)/N + (6Kμ6 − 3μ6 − 3μ8)/(components N) (Gaussian: −90/(components N), the
// exact factor k²/((k+2)(k+4)) to O(1/N)).
double snapshot_sixth_bias(double K, double mu6, double mu8, int N, int components);
// μ6 with that bias removed, K the unbiased kurtosis; mu8_raw of the snapshot-scaled values is
// corrected inside by its Gaussian factor (k+2)(k+4)(k+6)/k³; without it (NaN) the Gaussian
// factor of μ6.
double unbiased_snapshot_sixth(double raw, double K, double mu8_raw, int N, int components);
// Third Sonine coefficient of a component distribution with kurtosis K and standardized sixth
// moment μ6: ⟨x⁶⟩/⟨x²⟩³ = 15 (1 + 3 a2 − a3) and K = 3 (1 + a2), so a3 = K − 2 − μ6/15.
double sonine_a3(double K, double mu6);

// Adds the fits of the distributions the scene asked for to summary.observables and
// summary.fits. `results` are all replicas, failed ones included (they are skipped).
void add_distribution_fits(const Scene& scene, std::span<const ReplicaResult> results,
                           const AnalysisOptions& options, Summary& summary);

}  // namespace roughgas::analysis
