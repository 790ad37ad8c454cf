#pragma once
// Standard error of the mean of a correlated time series by blocking (Flyvbjerg & Petersen,
// J. Chem. Phys. 91, 461 (1989)), and the standard error of replica means.
//
// Conventions: the integrated autocorrelation time is τ_int = 1 + 2 Σ_{t≥1} ρ(t) (in units of
// the sampling interval), so SE² = τ_int σ²/N; an iid series has τ_int = 1 and AR(1) has
// (1 + φ)/(1 − φ).
#include <cstddef>
#include <span>
#include <string>
#include <vector>

namespace roughgas::stats {

// One blocking level: the series averaged in blocks of block_size = 2^level samples.
struct BlockingLevel {
  int level = 0;
  std::size_t block_size = 1;
  std::size_t blocks = 0;  // floor(N / block_size); the tail that does not fill a block is dropped
  double se = 0.0;         // sqrt(var(block means) / blocks), var with blocks − 1
  double se_error = 0.0;   // se / sqrt(2 (blocks − 1)), the Gaussian error of se itself
};

struct BlockingOptions {
  // A level is a candidate only with at least this many blocks (se then uncertain by <= 27 %).
  std::size_t min_blocks = 8;
  // Below this many blocks at the chosen level the note warns that se is imprecise.
  std::size_t warn_blocks = 100;
  // A series shorter than this many τ_int cannot give a reliable τ (docs/statistics.md).
  double min_length_in_tau = 50.0;
};

struct BlockingResult {
  std::size_t n = 0;      // samples
  double mean = 0.0;      // of the whole series
  double naive_se = 0.0;  // iid estimate sqrt(var / N): too small for a correlated series
  double se = 0.0;        // at the chosen level
  double se_error = 0.0;  // error of se at the chosen level
  double tau_int = 1.0;   // (se / naive_se)², τ = 1 + 2Σρ convention
  int level = 0;          // chosen level
  std::size_t block_size = 1;
  std::size_t blocks = 0;  // blocks at the chosen level
  bool reliable = false;   // plateau criterion met, N >= min_length_in_tau · τ_int, finite data
  std::string note;        // human-readable reason for the choice / the warnings
  std::vector<BlockingLevel> levels;  // all levels with >= 2 blocks
};

// All levels 0, 1, … while at least 2 blocks remain.
std::vector<BlockingLevel> blocking_levels(std::span<const double> series);

// Blocking with automatic level choice: the smallest level with block size B (samples per
// block) satisfying B³ > 2N (se_B/se_0)⁴ (Lee, Needs et al., Phys. Rev. E 83, 066706 (2011)),
// among levels with >= min_blocks blocks. If none qualifies the largest se among the
// candidate levels is used and the result is flagged unreliable.
// Edge cases: N = 0 gives mean = se = 0; N = 1 gives se = 0; a constant series gives
// se = 0 and τ_int = 1; non-finite data give NaN errors. All are flagged unreliable except
// the constant series (N >= 2).
BlockingResult blocking_analysis(std::span<const double> series, const BlockingOptions& opts = {});

// Standard error of the ensemble mean from the spread of independent replica means:
// sample SD / sqrt(R). Needs R >= 2; otherwise available = false and se = 0 (never NaN).
struct ReplicaMeanSE {
  std::size_t replicas = 0;
  double mean = 0.0;  // mean of the replica means (0 if R = 0)
  double se = 0.0;
  bool available = false;  // R >= 2 and all means finite
  std::string note;
};
ReplicaMeanSE replica_mean_se(std::span<const double> replica_means);

}  // namespace roughgas::stats
