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

BootstrapResult bootstrap(int n_replicas, const ReplicaStatistic& statistic, int resamples,
                          std::uint64_t seed, int threads, const std::atomic<bool>* stop) {
  if (n_replicas < 1) throw std::invalid_argument("bootstrap: n_replicas must be >= 1");
  if (resamples < 1) throw std::invalid_argument("bootstrap: resamples must be >= 1");
  if (!statistic) throw std::invalid_argument("bootstrap: empty statistic");
  const auto n = static_cast<std::size_t>(n_replicas);
  const auto nb = static_cast<std::size_t>(resamples);
  const bool do_jack = n_replicas >= 2;
  const std::size_t n_tasks = 1 + nb + (do_jack ? n : 0);

  // Task 0: full sample; 1..nb: resamples; then leave-one-out. Each writes its own slot.
  std::vector<double> values(n_tasks, 0.0);
  const auto stopped = [&] { return stop && stop->load(std::memory_order_relaxed); };
  auto run_task = [&](std::size_t task) {
    if (stopped()) return;  // the result is discarded below
    std::vector<int> m(n, 1);
    if (task >= 1 && task <= nb) {
      std::fill(m.begin(), m.end(), 0);
      std::mt19937_64 rng(stream_seed(seed, task - 1));
      for (std::size_t j = 0; j < n; ++j) ++m[bounded(rng, n)];
    } else if (task > nb) {
      m[task - nb - 1] = 0;
    }
    values[task] = evaluate(statistic, m);
  };

  unsigned n_threads = threads > 0 ? static_cast<unsigned>(threads)
                                   : std::max(1u, std::thread::hardware_concurrency());
  n_threads = static_cast<unsigned>(std::min<std::size_t>(n_threads, n_tasks));
  if (n_threads <= 1) {
    for (std::size_t t = 0; t < n_tasks; ++t) run_task(t);
  } else {
    std::atomic<std::size_t> next{0};
    std::vector<std::thread> pool;
    pool.reserve(n_threads);
    for (unsigned w = 0; w < n_threads; ++w) {
      pool.emplace_back([&] {
        for (std::size_t t; (t = next.fetch_add(1)) < n_tasks;) run_task(t);
      });
    }
    for (auto& th : pool) th.join();
  }

  BootstrapResult res;
  res.n_resamples = resamples;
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
    res.note = std::to_string(res.n_failed) + " of " + std::to_string(resamples) +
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
  for (std::size_t i = 0; i < n; ++i) {
    if (std::isnan(values[1 + nb + i])) ++res.n_jackknife_failed;
  }
  if (res.n_jackknife_failed > 0) {
    fallback(std::to_string(res.n_jackknife_failed) + " jackknife values failed");
    return res;
  }
  res.jackknife.assign(values.begin() + static_cast<std::ptrdiff_t>(1 + nb), values.end());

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
  jmean /= static_cast<double>(n);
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
