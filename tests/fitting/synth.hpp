// Synthetic generalized-normal data for the fitting tests.
#pragma once

#include <gsl/gsl_randist.h>
#include <gsl/gsl_rng.h>

#include <cmath>
#include <cstdint>
#include <memory>
#include <vector>

#include "fitting/gennorm_fit.hpp"
#include "fitting/seeding.hpp"

namespace roughgas::fitting::test {

using RngPtr = std::unique_ptr<gsl_rng, decltype(&gsl_rng_free)>;

inline RngPtr make_rng(std::uint64_t seed, std::uint64_t stream) {
  RngPtr r(gsl_rng_alloc(gsl_rng_mt19937), gsl_rng_free);
  gsl_rng_set(r.get(), static_cast<unsigned long>(stream_seed(seed, stream)));
  return r;
}

// n samples of the unit-variance generalized normal with shape alpha.
inline std::vector<double> draw(gsl_rng* rng, double alpha, std::size_t n) {
  const double s = gennorm_scale(alpha, 1.0);
  std::vector<double> x(n);
  for (auto& v : x) v = gsl_ran_exppow(rng, s, alpha);
  return x;
}

// Equal-width histogram over [lo, hi]; out-of-range samples are dropped.
inline std::vector<double> histogram(const std::vector<double>& x, double lo, double hi,
                                     std::size_t bins) {
  std::vector<double> c(bins, 0.0);
  const double w = (hi - lo) / static_cast<double>(bins);
  for (double v : x) {
    if (!(v >= lo && v < hi)) continue;
    auto i = static_cast<std::size_t>((v - lo) / w);
    if (i >= bins) i = bins - 1;
    c[i] += 1.0;
  }
  return c;
}

struct Summary {
  double mean = 0, sd = 0;
};

inline Summary summarise(const std::vector<double>& v) {
  Summary s;
  for (double x : v) s.mean += x;
  s.mean /= static_cast<double>(v.size());
  for (double x : v) s.sd += (x - s.mean) * (x - s.mean);
  s.sd = std::sqrt(s.sd / static_cast<double>(v.size() - 1));
  return s;
}

}  // namespace roughgas::fitting::test
