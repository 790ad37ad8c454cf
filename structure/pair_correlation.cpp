#include "structure/pair_correlation.hpp"

#include <cmath>
#include <numbers>

#include "structure/neighbours.hpp"

namespace roughgas::structure {

void PairCorrelation::add(const engine::Snapshot& s) {
  const std::size_t B = bins();
  std::vector<double> h(B, 0.0);
  const auto count = [&](double r2) {
    const double k = (std::sqrt(r2) - 2.0) / kDr;
    h[k <= 0 ? 0 : static_cast<std::size_t>(k)] += 1.0;
  };
  const double N = static_cast<double>(s.x.size());
  if (s.dimension == 3) {
    for_pairs3(s.x, s.y, s.z, s.box, kRMax,
               [&](std::size_t, std::size_t, double, double, double, double r2) { count(r2); });
    // Pairs in a shell over the ideal-gas expectation N (N - 1) / 2 * volume / L^3.
    const double pairs = 0.5 * N * (N - 1.0) / (s.box * s.box * s.box);
    for (std::size_t k = 0; k < B; ++k) {
      const double r0 = 2.0 + static_cast<double>(k) * kDr, r1 = r0 + kDr;
      h[k] /= pairs * (4.0 / 3.0) * std::numbers::pi * (r1 * r1 * r1 - r0 * r0 * r0);
    }
  } else {
    for_pairs(s.x, s.y, s.box, kRMax,
              [&](std::size_t, std::size_t, double, double, double r2) { count(r2); });
    // Pairs in a shell over the ideal-gas expectation N (N - 1) / 2 * area / L^2.
    const double pairs = 0.5 * N * (N - 1.0) / (s.box * s.box);
    for (std::size_t k = 0; k < B; ++k) {
      const double r0 = 2.0 + static_cast<double>(k) * kDr, r1 = r0 + kDr;
      h[k] /= pairs * std::numbers::pi * (r1 * r1 - r0 * r0);
    }
  }
  g_.add(h);
  contact_.push_back(contact_value(h));
}

double PairCorrelation::contact_value(std::span<const double> g) {
  // Normal equations of y = c0 + c1 u + c2 u^2 with u = r - 2 (well conditioned: u < 0.16).
  double S[5] = {0, 0, 0, 0, 0}, T[3] = {0, 0, 0};
  for (int k = 0; k < kContactBins; ++k) {
    const double u = r_of(static_cast<std::size_t>(k)) - 2.0, y = g[static_cast<std::size_t>(k)];
    double p = 1.0;
    for (int e = 0; e < 5; ++e) {
      S[e] += p;
      if (e < 3) T[e] += p * y;
      p *= u;
    }
  }
  // Cramer's rule on the 3x3 system [S0 S1 S2; S1 S2 S3; S2 S3 S4] c = T; c0 is g(2a).
  const auto det3 = [](double a, double b, double c, double d, double e, double f, double g2,
                       double h, double i) {
    return a * (e * i - f * h) - b * (d * i - f * g2) + c * (d * h - e * g2);
  };
  const double D = det3(S[0], S[1], S[2], S[1], S[2], S[3], S[2], S[3], S[4]);
  const double D0 = det3(T[0], S[1], S[2], T[1], S[2], S[3], T[2], S[3], S[4]);
  return D0 / D;
}

}  // namespace roughgas::structure
