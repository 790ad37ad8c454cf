#pragma once
// Test helpers: stationary AR(1) series x_{t+1} = φ x_t + ε_t with unit-variance Gaussian
// innovations, and its exact standard error of the mean.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <random>
#include <vector>

namespace roughgas::stats::testing {

// Marginal variance σ²_x = 1/(1 − φ²); x_0 is drawn from it so there is no transient.
inline std::vector<double> ar1(std::size_t n, double phi, std::uint64_t seed, double offset = 0.0) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> g(0.0, 1.0);
  std::vector<double> x(n);
  double v = g(rng) / std::sqrt(1.0 - phi * phi);
  for (std::size_t i = 0; i < n; ++i) {
    x[i] = offset + v;
    v = phi * v + g(rng);
  }
  return x;
}

// Exact Var(x̄_n) = σ²_x/n [1 + 2 Σ_{k=1}^{n−1} (1 − k/n) φ^k]; → σ²_x (1+φ)/(1−φ)/n.
inline double ar1_exact_se(std::size_t n, double phi) {
  const double s2 = 1.0 / (1.0 - phi * phi);
  const double dn = static_cast<double>(n);
  double sum = 0.0, pk = 1.0;
  for (std::size_t k = 1; k < n; ++k) {
    pk *= phi;
    if (pk < 1e-300) break;
    sum += (1.0 - static_cast<double>(k) / dn) * pk;
  }
  return std::sqrt(s2 / dn * (1.0 + 2.0 * sum));
}

}  // namespace roughgas::stats::testing
