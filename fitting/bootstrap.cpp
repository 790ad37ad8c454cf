#include "fitting/bootstrap.hpp"

#include <gsl/gsl_cdf.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>
#include <thread>

#include "fitting/seeding.hpp"
#include "fitting/work_context.hpp"

namespace roughgas::fitting {
namespace {

constexpr double kTail68 = 0.5 * (1.0 - 0.682689492137086);  // one-sigma central interval
constexpr double kTail95 = 0.025;

// Unbiased draw in [0, n) by rejection: portable, unlike std::uniform_int_distribution.
std::uint64_t bounded(std::mt19937_64& rng, std::uint64_t n) {
  const std::uint64_t limit =
      std::numeric_limits<std::uint64_t>::max() - std::numeric_limits<std::uint64_t>::max() % n;
  std::uint64_t x;
  do {
    x = rng();
  } while (x >= limit);
  return x % n;
}

double evaluate(const ReplicaStatistic& statistic, std::span<const int> m) {
  try {
    const double v = statistic(m);
    return std::isfinite(v) ? v : std::numeric_limits<double>::quiet_NaN();
  } catch (...) {
    // A failed resample is excluded and counted, not fatal.
    return std::numeric_limits<double>::quiet_NaN();
  }
}

Interval percentile(std::span<const double> sorted, double tail) {
  return {quantile_sorted(sorted, tail), quantile_sorted(sorted, 1.0 - tail)};
}

}  // namespace

double quantile_sorted(std::span<const double> sorted, double p) {
  if (sorted.empty()) throw std::invalid_argument("quantile of an empty sample");
  p = std::clamp(p, 0.0, 1.0);
  const double h = p * static_cast<double>(sorted.size() - 1);
  const auto i = static_cast<std::size_t>(std::floor(h));
  if (i + 1 >= sorted.size()) return sorted.back();
  return sorted[i] + (h - static_cast<double>(i)) * (sorted[i + 1] - sorted[i]);
}

double sd_relative_error(std::span<const double> v) {
  const double B = static_cast<double>(v.size());
  if (v.size() < 4) return std::numeric_limits<double>::infinity();
  double mean = 0.0;
  for (double x : v) mean += x;
  mean /= B;
  double m2 = 0.0, m4 = 0.0;
  for (double x : v) {
    const double d2 = (x - mean) * (x - mean);
    m2 += d2;
    m4 += d2 * d2;
  }
  m2 /= B;
  m4 /= B;
  if (!(m2 > 0.0)) return 0.0;
  const double excess = std::max(m4 / (m2 * m2) - (B - 3.0) / (B - 1.0), 0.0);
  return 0.5 * std::sqrt(excess / B);
}

std::vector<double> grouped_jackknife(std::span<const int> group_of, int groups,
                                      const ReplicaStatistic& statistic, int threads,
                                      const std::atomic<bool>* stop) {
  std::vector<double> values(static_cast<std::size_t>(std::max(groups, 0)),
                             std::numeric_limits<double>::quiet_NaN());
  parallel_for(values.size(), std::max(threads, 1), [&](std::size_t g) {
    if (stop && stop->load(std::memory_order_relaxed)) return;
    std::vector<int> m(group_of.size());
    for (std::size_t i = 0; i < m.size(); ++i) m[i] = group_of[i] == static_cast<int>(g) ? 0 : 1;
    values[g] = evaluate(statistic, m);
  });
  return values;
}

double jackknife_standard_error(std::span<const double> values) {
  const double G = static_cast<double>(values.size());
  double mean = 0.0;
  for (double v : values) mean += v;
  mean /= G;
  double ss = 0.0;
  for (double v : values) ss += (v - mean) * (v - mean);
  return std::sqrt(ss * (G - 1.0) / G);
}

BootstrapResult bootstrap(int n_replicas, const ReplicaStatistic& statistic, int resamples,
                          std::uint64_t seed, int threads, const std::atomic<bool>* stop,
                          double error_of_error) {
  if (n_replicas < 1) throw std::invalid_argument("bootstrap: n_replicas must be >= 1");
  if (resamples < 1) throw std::invalid_argument("bootstrap: resamples must be >= 1");
  if (!statistic) throw std::invalid_argument("bootstrap: empty statistic");
  const auto n = static_cast<std::size_t>(n_replicas);
  const auto max_nb = static_cast<std::size_t>(resamples);
  const bool do_jack = n_replicas >= 2;
  const bool adaptive = error_of_error > 0.0;
  const int n_threads = threads > 0 ? threads : default_thread_count();

  // values[0]: full sample; values[k], k >= 1: resample k - 1. Each task writes its own slot.
  std::vector<double> values(1, 0.0);
  // Leave-one-out for up to kMaxJackknifeGroups units; beyond, delete-a-group (contiguous
  // groups): the acceleration sum(U^3)/sum(U^2)^1.5 keeps its expectation, since third and
  // second cumulants both add over a group, and 128 units cost 32 refits instead of 128.
  const std::size_t groups = n <= kMaxJackknifeGroups ? n : kJackknifeGroupsBeyond;
  std::vector<double> jack;
  const auto stopped = [&] { return stop && stop->load(std::memory_order_relaxed); };
  std::size_t nb = 0;  // resamples run so far
  // Resamples [nb, upto) (and the full sample with the first batch).
  const auto run_resamples = [&](std::size_t upto) {
    const std::size_t from = nb, first_task = nb == 0 ? 0 : nb + 1;
    values.resize(upto + 1, 0.0);
    parallel_for(
        upto + 1 - first_task, n_threads,
        [&](std::size_t i) {
          if (stopped()) return;  // the result is discarded below
          const std::size_t task = first_task + i;
          std::vector<int> m(n, 1);
          if (task >= 1) {
            std::fill(m.begin(), m.end(), 0);
            std::mt19937_64 rng(stream_seed(seed, task - 1));
            for (std::size_t j = 0; j < n; ++j) ++m[bounded(rng, n)];
          }
          values[task] = evaluate(statistic, m);
        },
        [&](std::size_t d) {
          // d tasks of this batch are done (the first batch includes the full sample).
          report_progress("bootstrap", static_cast<int>(from + d - (first_task == 0 ? 1 : 0)),
                          resamples);
        });
    nb = upto;
  };
  const auto valid_values = [&] {
    std::vector<double> v;
    v.reserve(nb);
    for (std::size_t k = 1; k <= nb; ++k)
      if (!std::isnan(values[k])) v.push_back(values[k]);
    return v;
  };

  constexpr std::size_t kFirstBatch = 100, kStep = 50;
  run_resamples(adaptive ? std::min(max_nb, kFirstBatch) : max_nb);
  double eoe = 0.0;
  while (!stopped()) {
    const auto v = valid_values();
    eoe = sd_relative_error(v);
    if (!adaptive || nb >= max_nb || eoe <= error_of_error || std::isnan(values[0])) break;
    // B scales as (error of error)^-2; 10 % margin, whole steps, at least one more step.
    double want = static_cast<double>(nb);
    if (std::isfinite(eoe) && v.size() >= 4) {
      want = static_cast<double>(v.size()) * 1.1 * (eoe / error_of_error) * (eoe / error_of_error);
      want *= static_cast<double>(nb) / static_cast<double>(v.size());  // failures run too
    }
    std::size_t next = static_cast<std::size_t>(std::ceil(std::min(want, 1e9) / kStep)) * kStep;
    next = std::min(std::max(next, nb + kStep), max_nb);
    run_resamples(next);
  }
  if (do_jack && !stopped()) {
    std::vector<int> group_of(n);
    for (std::size_t g = 0; g < groups; ++g)
      for (std::size_t i = g * n / groups; i < (g + 1) * n / groups; ++i)
        group_of[i] = static_cast<int>(g);
    jack = grouped_jackknife(group_of, static_cast<int>(groups), statistic, n_threads, stop);
  }
  report_progress("bootstrap", static_cast<int>(nb), static_cast<int>(nb), true);

  BootstrapResult res;
  res.n_resamples = static_cast<int>(nb);
  res.max_resamples = resamples;
  res.error_of_error = eoe;
  if (stopped()) {
    res.interrupted = true;
    res.note = "interrupted";
    return res;
  }
  const double theta = values[0];
  for (std::size_t k = 1; k <= nb; ++k) {
    if (std::isnan(values[k])) {
      ++res.n_failed;
    } else {
      res.resamples.push_back(values[k]);
    }
  }
  res.n_valid = static_cast<int>(res.resamples.size());
  if (std::isnan(theta)) {
    res.note = "the statistic failed on the full sample";
    return res;
  }
  res.estimate = theta;
  if (res.n_valid < 2) {
    res.note = "fewer than two valid resamples";
    return res;
  }
  if (res.n_failed > 0) {
    res.note = std::to_string(res.n_failed) + " of " + std::to_string(nb) +
               " resamples failed and were excluded";
  }

  // Moments in resample order (fixed order: bit-identical for any thread count).
  double sum = 0.0;
  for (double v : res.resamples) sum += v;
  res.mean = sum / res.n_valid;
  double ss = 0.0;
  for (double v : res.resamples) ss += (v - res.mean) * (v - res.mean);
  res.standard_error = std::sqrt(ss / (res.n_valid - 1));
  res.bias = res.mean - theta;

  std::vector<double> sorted = res.resamples;
  std::sort(sorted.begin(), sorted.end());
  res.percentile_68 = percentile(sorted, kTail68);
  res.percentile_95 = percentile(sorted, kTail95);
  res.basic_68 = {2.0 * theta - res.percentile_68.hi, 2.0 * theta - res.percentile_68.lo};
  res.basic_95 = {2.0 * theta - res.percentile_95.hi, 2.0 * theta - res.percentile_95.lo};
  res.bca_68 = res.percentile_68;
  res.bca_95 = res.percentile_95;
  res.ok = true;

  // BCa: z0 from the share below the estimate, acceleration from the jackknife.
  auto fallback = [&](const std::string& why) {
    res.note += (res.note.empty() ? "" : "; ") + std::string("BCa undefined (") + why +
                "): percentile intervals used instead";
  };
  if (!do_jack) {
    fallback("needs at least two replicas for the jackknife");
    return res;
  }
  for (std::size_t i = 0; i < jack.size(); ++i) {
    if (std::isnan(jack[i])) ++res.n_jackknife_failed;
  }
  if (res.n_jackknife_failed > 0) {
    fallback(std::to_string(res.n_jackknife_failed) + " jackknife values failed");
    return res;
  }
  res.jackknife = std::move(jack);

  const auto below = std::lower_bound(sorted.begin(), sorted.end(), theta) - sorted.begin();
  const auto not_above = std::upper_bound(sorted.begin(), sorted.end(), theta) - sorted.begin();
  const double p0 = (static_cast<double>(below) + 0.5 * static_cast<double>(not_above - below)) /
                    static_cast<double>(res.n_valid);
  if (!(p0 > 0.0 && p0 < 1.0)) {
    fallback("z0 infinite: all resamples lie on one side of the estimate");
    return res;
  }
  const double z0 = gsl_cdf_ugaussian_Pinv(p0);

  double jmean = 0.0;
  for (double v : res.jackknife) jmean += v;
  jmean /= static_cast<double>(res.jackknife.size());
  double s2 = 0.0, s3 = 0.0;
  for (double v : res.jackknife) {
    const double d = jmean - v;
    s2 += d * d;
    s3 += d * d * d;
  }
  if (!(s2 > 0.0) || sorted.front() == sorted.back()) {
    fallback(sorted.front() == sorted.back() ? "degenerate bootstrap distribution"
                                             : "all jackknife values are equal");
    return res;
  }
  const double a = s3 / (6.0 * std::pow(s2, 1.5));

  bool valid = std::isfinite(z0) && std::isfinite(a);
  auto adjusted = [&](double tail) {
    const double z = gsl_cdf_ugaussian_Pinv(tail);
    const double den = 1.0 - a * (z0 + z);
    if (!(den > 0.0)) {
      valid = false;
      return tail;
    }
    return gsl_cdf_ugaussian_P(z0 + (z0 + z) / den);
  };
  const Interval b68{quantile_sorted(sorted, adjusted(kTail68)),
                     quantile_sorted(sorted, adjusted(1.0 - kTail68))};
  const Interval b95{quantile_sorted(sorted, adjusted(kTail95)),
                     quantile_sorted(sorted, adjusted(1.0 - kTail95))};
  if (!valid) {
    fallback("acceleration too large: adjusted levels undefined");
    return res;
  }
  res.bca_valid = true;
  res.z0 = z0;
  res.acceleration = a;
  res.bca_68 = b68;
  res.bca_95 = b95;
  return res;
}

}  // namespace roughgas::fitting
