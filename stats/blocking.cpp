#include "stats/blocking.hpp"

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "stats/moments.hpp"

namespace roughgas::stats {
namespace {

std::string format(const char* fmt, double a, double b = 0.0, double c = 0.0) {
  char buf[256];
  std::snprintf(buf, sizeof buf, fmt, a, b, c);
  return buf;
}

bool all_finite(std::span<const double> x) {
  for (double v : x)
    if (!std::isfinite(v)) return false;
  return true;
}

}  // namespace

std::vector<BlockingLevel> blocking_levels(std::span<const double> series) {
  std::vector<BlockingLevel> levels;
  std::vector<double> v(series.begin(), series.end());
  std::size_t block_size = 1;
  for (int level = 0; v.size() >= 2; ++level) {
    Moments m;  // Welford: stable for series far from zero (energies, temperatures)
    for (double x : v) m.add(x);
    const double nb = static_cast<double>(v.size());
    BlockingLevel l;
    l.level = level;
    l.block_size = block_size;
    l.blocks = v.size();
    l.se = std::sqrt(m.variance() / nb);
    l.se_error = l.se / std::sqrt(2.0 * (nb - 1.0));
    levels.push_back(l);
    // Halve: pairwise means; an odd last block is dropped.
    const std::size_t half = v.size() / 2;
    for (std::size_t i = 0; i < half; ++i) v[i] = 0.5 * (v[2 * i] + v[2 * i + 1]);
    v.resize(half);
    block_size *= 2;
  }
  return levels;
}

BlockingResult blocking_analysis(std::span<const double> series, const BlockingOptions& opts) {
  BlockingResult r;
  r.n = series.size();
  if (r.n == 0) {
    r.mean = 0.0;
    r.se = r.naive_se = r.se_error = 0.0;
    r.note = "empty series: no mean, no error";
    return r;
  }
  Moments m;
  for (double x : series) m.add(x);
  r.mean = m.mean();
  if (r.n == 1) {
    r.se = r.naive_se = r.se_error = 0.0;
    r.blocks = 1;
    r.note = "single sample: no error estimate";
    return r;
  }
  if (!all_finite(series)) {
    r.se = r.naive_se = r.se_error = std::nan("");
    r.tau_int = std::nan("");
    r.note = "series contains non-finite values";
    return r;
  }
  r.levels = blocking_levels(series);
  const BlockingLevel& l0 = r.levels.front();
  r.naive_se = l0.se;
  if (!(l0.se > 0.0)) {  // constant series: nothing fluctuates, nothing is correlated
    r.se = r.se_error = 0.0;
    r.tau_int = 1.0;
    r.blocks = r.n;
    r.reliable = true;
    r.note = "constant series: zero error";
    return r;
  }

  // Lee et al. criterion. Blocks of B samples leave a truncation bias O(τ/B) in se_B², while
  // its statistical error is √(2B/N); balancing them gives B³ ∝ N τ² with τ ≈ (se_B/se_0)².
  // The constant 2 follows Lee et al.; B counts samples per block, not blocks.
  const double n = static_cast<double>(r.n);
  const BlockingLevel* chosen = nullptr;
  const BlockingLevel* largest = nullptr;  // fallback: largest se among candidate levels
  for (const BlockingLevel& l : r.levels) {
    if (l.blocks < opts.min_blocks) break;
    if (!largest || l.se > largest->se) largest = &l;
    const double b = static_cast<double>(l.block_size);
    const double ratio2 = (l.se / l0.se) * (l.se / l0.se);
    if (b * b * b > 2.0 * n * ratio2 * ratio2) {
      chosen = &l;
      break;
    }
  }
  const bool plateau = chosen != nullptr;
  if (!chosen) chosen = largest ? largest : &l0;

  r.level = chosen->level;
  r.block_size = chosen->block_size;
  r.blocks = chosen->blocks;
  r.se = chosen->se;
  r.se_error = chosen->se_error;
  r.tau_int = (r.se / r.naive_se) * (r.se / r.naive_se);
  const bool long_enough = n >= opts.min_length_in_tau * r.tau_int;
  r.reliable = plateau && long_enough;

  if (plateau) {
    r.note = format("plateau at block size %.0f (%.0f blocks), tau_int = %.3g", r.block_size,
                    r.blocks, r.tau_int);
  } else if (largest) {
    r.note = format(
        "plateau not reached with >= %.0f blocks; using the largest error (block size %.0f): "
        "a lower bound",
        static_cast<double>(opts.min_blocks), r.block_size);
  } else {
    r.note = format("too short for blocking (%.0f samples < %.0f blocks): iid error only", n,
                    static_cast<double>(opts.min_blocks));
  }
  if (r.blocks < opts.warn_blocks && r.blocks >= 2)
    r.note += format("; only %.0f blocks: error uncertain by %.0f%%", r.blocks,
                     100.0 / std::sqrt(2.0 * (r.blocks - 1.0)));
  if (!long_enough)
    r.note += format("; series of %.0f samples is shorter than %.0f tau_int: tau unreliable", n,
                     opts.min_length_in_tau);
  return r;
}

ReplicaMeanSE replica_mean_se(std::span<const double> replica_means) {
  ReplicaMeanSE r;
  r.replicas = replica_means.size();
  if (r.replicas == 0) {
    r.note = "no replicas: error unavailable";
    return r;
  }
  if (!all_finite(replica_means)) {
    r.note = "non-finite replica mean: error unavailable";
    return r;  // mean stays 0: NaN-free by contract
  }
  Moments m;
  for (double x : replica_means) m.add(x);  // fixed (replica) order
  r.mean = m.mean();
  if (r.replicas < 2) {
    r.note = "one replica: error unavailable (needs >= 2 independent replicas)";
    return r;
  }
  r.se = m.standard_error();
  r.available = true;
  r.note = format("SD of %.0f replica means / sqrt(R); relative uncertainty of the error ~%.0f%%",
                  static_cast<double>(r.replicas),
                  100.0 / std::sqrt(2.0 * (static_cast<double>(r.replicas) - 1.0)));
  return r;
}

}  // namespace roughgas::stats
