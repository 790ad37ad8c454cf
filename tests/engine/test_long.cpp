// Longer statistical checks (label "long").
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include "engine/simulation.hpp"
#include "physics_laws.hpp"

using namespace roughgas::engine;

TEST(Long, EnskogRateLargeSystem) {
  Model m;
  m.N = 10000;
  m.area_fraction = 0.34;
  Simulation s(m, 4, 0);
  s.advance(1e9, 500000);
  const double T = s.T_tr();
  std::vector<double> rate;
  for (int b = 0; b < 50; ++b) {
    const double t0 = s.time();
    const auto c0 = s.counters().collisions;
    s.advance(1e9, c0 + 400000);
    rate.push_back(2.0 * 400000 / (m.N * (s.time() - t0)) / std::sqrt(T));
  }
  double mean = 0, var = 0;
  for (double r : rate) mean += r / rate.size();
  for (double r : rate) var += (r - mean) * (r - mean) / (rate.size() - 1);
  const double err = std::sqrt(var / rate.size());
  std::printf("N=10000 Enskog ratio %.5f +- %.5f (theory %.5f)\n", mean, err, laws::enskog(0.34));
  EXPECT_GT(mean, 1.495 - 2 * err);
  EXPECT_LT(mean, 1.500 + 2 * err);
  EXPECT_GE(s.min_gap(), -1e-9);
}

TEST(Long, ElasticEnergyOverManyCollisions) {
  Model m;
  m.N = 1000;
  m.area_fraction = 0.34;
  m.r_t = 1.0;  // rough elastic: energy conserved, spins exchange
  Simulation s(m, 6, 0);
  const double E0 = s.kinetic_energy();
  s.advance(1e12, 20000000);
  std::printf("rough elastic: relative energy drift %.2e after 2e7 collisions, t=%.1f\n",
              s.kinetic_energy() / E0 - 1, s.time());
  EXPECT_NEAR(s.kinetic_energy() / E0, 1.0, 1e-10);
  EXPECT_GE(s.min_gap(), -1e-9);
}
