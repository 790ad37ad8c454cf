// Bootstrap over replicas (docs/statistics.md): replicas are the independent units, so replica
// indices are resampled with replacement, never samples.
#pragma once

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <span>
#include <string>
#include <vector>

namespace roughgas::fitting {

// The statistic receives the multiplicity of every replica (length n_replicas): the full
// sample is all ones, a bootstrap resample has multiplicities summing to n_replicas, a
// jackknife sample has one zero and sums to n_replicas - 1. Build a weighted merge from it.
// It may throw or return NaN/inf: such a resample is excluded and counted as failed.
// With threads > 1 it is called concurrently and must be thread-safe.
using ReplicaStatistic = std::function<double(std::span<const int> multiplicity)>;

struct Interval {
  double lo = 0.0;
  double hi = 0.0;
  bool contains(double x) const { return lo <= x && x <= hi; }
};

struct BootstrapResult {
  bool ok = false;                           // the estimate and at least two resamples are valid
  std::string note;                          // what went wrong or which fallback was taken
  double estimate = 0.0;                     // the statistic on the full sample
  double standard_error = 0.0;               // SD (n - 1) of the valid resamples
  double mean = 0.0;                         // mean of the valid resamples
  double bias = 0.0;                         // mean - estimate
  Interval percentile_68, basic_68, bca_68;  // central 68.27 % intervals
  Interval percentile_95, basic_95, bca_95;  // central 95 % intervals
  bool bca_valid = false;                    // false: bca_* are copies of percentile_* (see note)
  double z0 = 0.0;                           // BCa bias correction (0 when invalid)
  double acceleration = 0.0;                 // BCa acceleration from the jackknife (0 when invalid)
  int n_resamples = 0;                       // run: the adaptive stop, or max_resamples
  int max_resamples = 0;                     // the most allowed (the `resamples` argument)
  double error_of_error = 0.0;  // relative standard error of standard_error at the stop
  int n_valid = 0;
  int n_failed = 0;  // statistic threw or returned a non-finite value
  int n_jackknife_failed = 0;
  std::vector<double> resamples;  // valid resample values in resample order
  // Leave-one-out values (up to kMaxJackknifeGroups units; beyond, kJackknifeGroupsBeyond
  // delete-a-group values of contiguous units); empty if any failed.
  std::vector<double> jackknife;
  bool interrupted = false;  // *stop ended it: ok = false, note "interrupted"
};

// Relative error of the standard error at which the adaptive bootstrap stops (about 300
// resamples for a Gaussian statistic instead of 1999).
inline constexpr double kDefaultErrorOfError = 0.05;
// The BCa acceleration's jackknife: leave-one-out up to this many units, else this many groups.
inline constexpr std::size_t kMaxJackknifeGroups = 64;
inline constexpr std::size_t kJackknifeGroupsBeyond = 32;

// Resample k draws its replica indices from std::mt19937_64 seeded with stream_seed(seed, k),
// so the result is bit-identical for any thread count.
// Adaptive (error_of_error > 0): resamples run in batches (first 100); after each, the relative
// standard error of the SD, sqrt((kurtosis - (B-3)/(B-1)) / B) / 2 of the B valid values, is
// compared with error_of_error and the next batch sized from it, up to `resamples` in all. The
// batch sizes depend only on the values, so the bits still do not depend on the thread count.
// error_of_error <= 0: exactly `resamples`.
// Progress ("bootstrap", done, resamples) goes to the calling thread's WorkScope. Quantiles are
// linear interpolation between order statistics (type 7); z0 counts ties with the estimate as half.
// threads <= 0 means default_thread_count() (fitting/work_context.hpp).
// stop: once *stop is true no further statistic is evaluated (one running on each thread
// finishes; give the statistic the same flag, e.g. GennormFitOptions::stop, to end it too) and
// the result comes back with ok = false and interrupted = true. nullptr: never.
BootstrapResult bootstrap(int n_replicas, const ReplicaStatistic& statistic, int resamples = 1999,
                          std::uint64_t seed = 1, int threads = 1,
                          const std::atomic<bool>* stop = nullptr,
                          double error_of_error = kDefaultErrorOfError);

// Delete-a-group jackknife: value g is the statistic with every unit of group g weighted 0 and
// the others 1 (group_of[i] in [0, groups) for each of the group_of.size() units). Groups are
// evaluated on `threads` threads, each into its own slot (bits independent of the thread
// count); a group whose statistic throws or is not finite, or that *stop skipped, is NaN.
std::vector<double> grouped_jackknife(std::span<const int> group_of, int groups,
                                      const ReplicaStatistic& statistic, int threads = 1,
                                      const std::atomic<bool>* stop = nullptr);

// The jackknife standard error of G delete-a-group values: sqrt((G - 1)/G * sum (v - mean)^2).
double jackknife_standard_error(std::span<const double> values);

// Relative standard error of the sample SD of `values` (B >= 4): sqrt((k - (B-3)/(B-1))/B)/2
// with k the sample kurtosis; 0 when the SD is 0.
double sd_relative_error(std::span<const double> values);

// Quantile (type 7) of sorted data; p in [0, 1]. Exposed for tests and callers.
double quantile_sorted(std::span<const double> sorted, double p);

}  // namespace roughgas::fitting
