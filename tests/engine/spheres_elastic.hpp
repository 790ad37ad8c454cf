#pragma once
// Elastic smooth spheres in equilibrium: measured collision rate and kurtosis (tests/engine).
#include <cmath>
#include <cstdio>
#include <span>
#include <vector>

#include "engine/simulation.hpp"
#include "physics_laws.hpp"

namespace roughgas::engine::spheres {

struct ElasticResult {
  double rate, rate_err, enskog, K, K_sd, drift, min_gap;
};

inline double component_kurtosis(std::span<const double> v) {
  double m2 = 0, m4 = 0;
  for (double x : v) m2 += x * x, m4 += x * x * x * x;
  m2 /= v.size();
  m4 /= v.size();
  return m4 / (m2 * m2);
}

// Blocks of `per` collisions after 50 collisions per sphere; K_sd is the standard error of
// the mean kurtosis for Gaussian components, sqrt(24 / (3 N blocks)).
inline ElasticResult spheres_elastic(double phi, int N, int blocks, std::uint64_t per) {
  Model m;
  m.dimension = 3;
  m.N = N;
  m.volume_fraction = phi;
  Simulation s(m, 11, 0);
  s.advance(1e9, 25ull * N);
  const double E0 = s.kinetic_energy(), T = s.T_tr();
  std::vector<double> rate;
  double K = 0, drift = 0;
  for (int b = 0; b < blocks; ++b) {
    const double t0 = s.time();
    const auto c0 = s.counters().collisions;
    s.advance(1e9, c0 + per);
    rate.push_back(2.0 * per / (m.N * (s.time() - t0)) / std::sqrt(T));
    K += (component_kurtosis(s.vx()) + component_kurtosis(s.vy()) + component_kurtosis(s.vz())) /
         (3.0 * blocks);
    drift = std::max(drift, std::abs(s.kinetic_energy() / E0 - 1));
  }
  double rm = 0, rs = 0;
  for (double x : rate) rm += x / blocks;
  for (double x : rate) rs += (x - rm) * (x - rm);
  ElasticResult r{rm,         std::sqrt(rs / (blocks - 1) / blocks), laws3::enskog(phi),
                  K,          std::sqrt(24.0 / (3.0 * N * blocks)),  drift,
                  s.min_gap()};
  std::printf(
      "phi %.2f N %d: rate/sqrt(T) %.5f +- %.5f, Enskog-CS %.5f (ratio %.4f); K %.4f +- %.4f; "
      "energy drift %.1e\n",
      phi, N, r.rate, r.rate_err, r.enskog, r.rate / r.enskog, r.K, r.K_sd, r.drift);
  return r;
}

}  // namespace roughgas::engine::spheres
