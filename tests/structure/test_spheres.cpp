// Elastic smooth spheres are equilibrium hard spheres: g(r) measured by observe.structure in
// 3D must reproduce Carnahan-Starling's contact value (computed here from the formula,
// independently of engine/model.hpp) and go to 1 far from contact.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <numeric>
#include <vector>

#include "engine/simulation.hpp"
#include "structure/observables.hpp"

namespace roughgas::structure {
namespace {

double carnahan_starling(double phi) {
  return (1 - phi / 2) / std::pow(1 - phi, 3);
}

double mean(const std::vector<double>& v) {
  return std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size());
}
double sem(const std::vector<double>& v) {
  const double m = mean(v);
  double s = 0;
  for (double x : v) s += (x - m) * (x - m);
  return std::sqrt(s / static_cast<double>(v.size() - 1) / static_cast<double>(v.size()));
}

// N elastic smooth spheres at phi: equilibrated for 30 collisions per sphere (the lattice
// start melts in a few), then `snapshots` snapshots one collision per sphere apart.
StructureData sample(int N, double phi, std::uint64_t seed, int snapshots) {
  engine::Model m;
  m.dimension = 3;
  m.N = N;
  m.volume_fraction = phi;
  m.r = 1.0;
  m.r_t = -1.0;
  engine::Simulation sim(m, seed, 0);
  sim.advance(std::numeric_limits<double>::infinity(), static_cast<std::uint64_t>(30 * N / 2));
  const double rate = 2.0 * static_cast<double>(sim.counters().collisions) / (N * sim.time());
  StructureData d;
  Requests q;
  q.on.set(Observable::structure, true);
  q.dimension = 3;
  d.start(q, m.box_length(), rate, sim.T_tr(), sim.time());
  engine::Snapshot snap;
  const double t0 = sim.time();
  for (int k = 0; k < snapshots; ++k) {
    sim.advance(t0 + k / rate);
    sim.snapshot(snap);
    d.add_snapshot(snap);
  }
  return d;
}

void expect_carnahan_starling(double phi, std::uint64_t seed) {
  const StructureData d = sample(1000, phi, seed, 600);
  ASSERT_TRUE(d.g);
  // Spheres get g(r) only; S(k), number fluctuations and clusters are 2D.
  EXPECT_FALSE(d.S || d.nf || d.clusters);
  const auto& c = d.g->contact_series();
  const double g = mean(c), e = sem(c), cs = carnahan_starling(phi);
  std::printf("phi = %.2f: g(2a) = %.4f +- %.4f (Carnahan-Starling %.4f, %+.2f %%)\n", phi, g, e,
              cs, 100 * (g / cs - 1));
  EXPECT_NEAR(g, cs, 0.02 * cs);
  EXPECT_LT(e, 0.007 * cs);  // the statistics can resolve the 2 %
  // Far from contact g(r) -> 1 (r in [9, 10): four diameters out); the 3D shell volume
  // normalises it (the 2D annulus would give r-dependent values ~ 3r/2 here).
  const auto& curve = d.g->curve();
  double far = 0;
  for (std::size_t k = curve.bins() - 50; k < curve.bins(); ++k) far += curve.mean(k) / 50;
  std::printf("           g(r) over [9a, 10a) = %.4f\n", far);
  EXPECT_NEAR(far, 1.0, 0.01);
}

TEST(HardSpheres, ContactValueOfGIsCarnahanStarlingsAtPhi02) {
  expect_carnahan_starling(0.2, 5);
}
TEST(HardSpheres, ContactValueOfGIsCarnahanStarlingsAtPhi03) {
  expect_carnahan_starling(0.3, 6);
}

}  // namespace
}  // namespace roughgas::structure
