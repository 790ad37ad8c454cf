// Rough spheres (dimension 3) against physical laws: the collision rule's conservation laws
// and energy formula, the lattice start, Maxwell and Enskog-Carnahan-Starling for elastic
// smooth spheres, energy conservation and exact energy books, kicks, checkpoint bits.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <random>
#include <span>
#include <vector>

#include "engine/checkpoint.hpp"
#include "engine/collision_rule.hpp"
#include "engine/initial_state.hpp"
#include "engine/simulation.hpp"
#include "physics_laws.hpp"
#include "spheres_elastic.hpp"

using namespace roughgas::engine;
using roughgas::engine::spheres::spheres_elastic;

namespace {

using V = std::array<double, 3>;
V cross(const V& a, const V& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
double dot(const V& a, const V& b) {
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

struct Pair {
  V n, v1, v2, w1, w2;
};

Pair random_pair(std::mt19937_64& rng) {
  std::normal_distribution<double> g(0.0, 1.0);
  Pair p;
  for (;;) {
    for (double& x : p.n) x = g(rng);
    const double l = std::sqrt(dot(p.n, p.n));
    for (double& x : p.n) x /= l;
    for (auto* v : {&p.v1, &p.v2, &p.w1, &p.w2})
      for (double& x : *v) x = g(rng);
    V v12{p.v1[0] - p.v2[0], p.v1[1] - p.v2[1], p.v1[2] - p.v2[2]};
    if (dot(v12, p.n) < 0) return p;  // approaching
  }
}

// Translational + rotational energy (M = a = 1, I = q).
double energy(const Pair& p, double q) {
  return 0.5 * (dot(p.v1, p.v1) + dot(p.v2, p.v2)) + 0.5 * q * (dot(p.w1, p.w1) + dot(p.w2, p.w2));
}
// Linear momentum and the angular momentum about the contact point: sphere 2 at the origin,
// sphere 1 at 2n, contact at n; L = sum (r - c) x v + q omega.
V momentum(const Pair& p) {
  return {p.v1[0] + p.v2[0], p.v1[1] + p.v2[1], p.v1[2] + p.v2[2]};
}
V angular(const Pair& p, double q) {
  const V r1 = p.n, r2{-p.n[0], -p.n[1], -p.n[2]};
  const V a = cross(r1, p.v1), b = cross(r2, p.v2);
  V L;
  for (int k = 0; k < 3; ++k) L[k] = a[k] + b[k] + q * (p.w1[k] + p.w2[k]);
  return L;
}
// The contact-point slip g = v12 - (w1 + w2) x n and its tangential part.
V slip_t(const Pair& p) {
  V s{p.w1[0] + p.w2[0], p.w1[1] + p.w2[1], p.w1[2] + p.w2[2]};
  const V sxn = cross(s, p.n);
  V g;
  for (int k = 0; k < 3; ++k) g[k] = p.v1[k] - p.v2[k] - sxn[k];
  const double gn = dot(g, p.n);
  for (int k = 0; k < 3; ++k) g[k] -= gn * p.n[k];
  return g;
}
double u_n(const Pair& p) {
  return dot({p.v1[0] - p.v2[0], p.v1[1] - p.v2[1], p.v1[2] - p.v2[2]}, p.n);
}

double apply(Pair& p, double r, double rt, double q) {
  const auto c = CollisionCoeffs::make(r, rt, q);
  return rt > -1.0
             ? collide3<true>(c, p.n.data(), p.v1.data(), p.w1.data(), p.v2.data(), p.w2.data())
             : collide3<false>(c, p.n.data(), p.v1.data(), p.w1.data(), p.v2.data(), p.w2.data());
}

}  // namespace

class CollisionRule3D : public ::testing::TestWithParam<std::pair<double, double>> {};

// Every collision: momentum and angular momentum about the contact conserved, the returned
// loss equal to the energy change and to (1-r^2)/4 u_n^2 + q/(1+q)(1-r_t^2)/4 |g_t|^2,
// u_n' = -r u_n and g_t' = -r_t g_t.
TEST_P(CollisionRule3D, ConservesMomentaAndRestitutesBothParts) {
  const auto [r, rt] = GetParam();
  std::mt19937_64 rng(7);
  for (double q : {0.4, 2.0 / 3.0, 0.1}) {
    for (int k = 0; k < 200; ++k) {
      Pair p = random_pair(rng);
      const Pair before = p;
      const double E0 = energy(p, q), un0 = u_n(p);
      const V gt0 = slip_t(p), P0 = momentum(p), L0 = angular(p, q);
      const double lost = apply(p, r, rt, q);
      const double formula =
          0.25 * (1 - r * r) * un0 * un0 + 0.25 * q / (1 + q) * (1 - rt * rt) * dot(gt0, gt0);
      EXPECT_NEAR(lost, formula, 1e-12 * (1 + formula));
      EXPECT_NEAR(E0 - energy(p, q), lost, 1e-12 * E0);
      const V P1 = momentum(p), L1 = angular(p, q), gt1 = slip_t(p);
      for (int c = 0; c < 3; ++c) {
        EXPECT_NEAR(P1[c], P0[c], 1e-13);
        EXPECT_NEAR(L1[c], L0[c], 1e-12);
        EXPECT_NEAR(gt1[c], -rt * gt0[c], 1e-12);
      }
      EXPECT_NEAR(u_n(p), -r * un0, 1e-12);
      if (rt == -1.0) {  // smooth: spins untouched, bit for bit
        EXPECT_EQ(p.w1, before.w1);
        EXPECT_EQ(p.w2, before.w2);
      }
      if (r == 1.0 && (rt == 1.0 || rt == -1.0)) {
        EXPECT_NEAR(energy(p, q), E0, 1e-12 * E0);
      }
    }
  }
}

INSTANTIATE_TEST_SUITE_P(RAndRt, CollisionRule3D,
                         ::testing::Values(std::pair{1.0, 1.0}, std::pair{1.0, -1.0},
                                           std::pair{0.1, 1.0}, std::pair{0.9, 0.5},
                                           std::pair{0.5, 0.0}, std::pair{0.7, -1.0},
                                           std::pair{0.0, -0.6}));

// In the plane (n, v in xy, omega along z) the 3D rule is the 2D rule.
TEST(CollisionRule3D, InThePlaneItIsTheDiskRule) {
  std::mt19937_64 rng(3);
  std::normal_distribution<double> g(0.0, 1.0);
  const auto c = CollisionCoeffs::make(0.3, 0.6, 0.4);
  for (int k = 0; k < 100; ++k) {
    const double a = g(rng);
    const double nx = std::cos(a), ny = std::sin(a);
    double vx1 = g(rng), vy1 = g(rng), w1 = g(rng), vx2 = g(rng), vy2 = g(rng), w2 = g(rng);
    double n3[3] = {nx, ny, 0}, v1[3] = {vx1, vy1, 0}, v2[3] = {vx2, vy2, 0};
    double s1[3] = {0, 0, w1}, s2[3] = {0, 0, w2};
    const double l3 = collide3<true>(c, n3, v1, s1, v2, s2);
    const double l2 = collide<true>(c, nx, ny, vx1, vy1, w1, vx2, vy2, w2);
    EXPECT_NEAR(l3, l2, 1e-13);
    EXPECT_NEAR(v1[0], vx1, 1e-13);
    EXPECT_NEAR(v1[1], vy1, 1e-13);
    EXPECT_NEAR(v2[0], vx2, 1e-13);
    EXPECT_NEAR(v2[1], vy2, 1e-13);
    EXPECT_NEAR(s1[2], w1, 1e-13);
    EXPECT_NEAR(s2[2], w2, 1e-13);
    EXPECT_EQ(v1[2], 0.0);
    EXPECT_EQ(s1[0], 0.0);
    EXPECT_EQ(s1[1], 0.0);
  }
}

// The lattice start prepares every N >= 64 at phi = 0.494 (freezing), spheres apart.
TEST(Spheres, LatticeStartPreparesFreezingDensityAtEveryN) {
  Model m;
  m.dimension = 3;
  m.volume_fraction = kFreezing3;
  for (int N = 64; N <= 1200; ++N) {
    m.N = N;
    const State3 s = initial_state_3d(m, 1, 0);
    double gap = kInf;
    for (int i = 0; i < N; ++i) gap = std::min(gap, s.gap_of(i));
    ASSERT_GE(gap, -1e-9) << "N = " << N;
  }
  for (int N : {4000, 12345, 100000}) {
    m.N = N;
    Simulation sim(m, 2, 0);
    EXPECT_GE(sim.min_gap(), -1e-9) << "N = " << N;
  }
}

// Elastic smooth spheres at phi = 0.2: Maxwellian components (K = 3) and the Enskog rate with
// the Carnahan-Starling contact value within 0.5 %, energy conserved, no overlap (phi = 0.1
// and 0.3 with more collisions: tests/engine/test_long_3d.cpp).
TEST(Spheres, ElasticSmoothAreMaxwellianAtTheEnskogRate) {
  const auto r = spheres_elastic(0.2, 2000, 10, 100000);
  EXPECT_NEAR(r.rate / r.enskog, 1.0, 0.005 + 2 * r.rate_err / r.enskog);
  EXPECT_NEAR(r.K, 3.0, 3 * r.K_sd);
  EXPECT_LT(r.drift, 1e-10);
  EXPECT_GE(r.min_gap, -1e-9);
}

// r = 1, r_t = 1: energy conserved by the rough rule too; r_t = -1 with spin kicks: the spins
// never couple and each kick raises T_rot = I<omega^2>/3 by T_dr.
TEST(Spheres, PerfectlyRoughElasticConservesEnergySmoothSpinsHeatByTdr) {
  Model m;
  m.dimension = 3;
  m.N = 500;
  m.volume_fraction = 0.25;
  m.r = 1.0;
  m.r_t = 1.0;
  Simulation s(m, 4, 0);
  const double E0 = s.kinetic_energy();
  s.advance(1e9, 100000);
  EXPECT_NEAR(s.kinetic_energy() / E0, 1.0, 1e-10);
  EXPECT_NEAR(s.counters().dissipated, 0.0, 1e-9 * E0);
  EXPECT_GT(std::abs(s.T_rot() - 1.0), 1e-3);  // energy did move between the two

  Model k = m;
  k.r = 0.8;
  k.r_t = -1.0;
  k.rotational = Driving{2.0, 0.05};
  Simulation h(k, 8, 0);
  const double Tr0 = h.T_rot();
  const int K = 400;
  h.advance((K + 0.5) / k.rotational->f_dr);
  ASSERT_EQ(h.counters().kicks, static_cast<std::uint64_t>(K));
  const double expect = K * k.rotational->T_dr;
  // var of the rise: each component's (4 T_rot0 K T_dr + 2 (K T_dr)^2)/N, three averaged.
  const double sigma = std::sqrt((4 * Tr0 * expect + 2 * expect * expect) / (3.0 * k.N));
  std::printf("T_rot rise %.4f expected %.4f +- %.4f\n", h.T_rot() - Tr0, expect, sigma);
  EXPECT_NEAR(h.T_rot() - Tr0, expect, 5 * sigma);
  EXPECT_NEAR(h.counters().injected, 1.5 * k.N * (h.T_rot() - Tr0), 1e-9 * k.N);
}

// Velocity kicks raise T_tr = M<v^2>/3 by T_dr (1 - 1/N) per kick and keep zero momentum.
TEST(Spheres, TranslationalKicksRaiseTtrByTdr) {
  Model m;
  m.dimension = 3;
  m.N = 1000;
  m.volume_fraction = 0.05;
  m.translational = Driving{50.0, 0.02};
  m.T_tr0 = 1.0;
  Simulation s(m, 9, 0);
  const int K = 200;
  s.advance((K + 0.5) / m.translational->f_dr);
  const double expect = 1.0 + K * 0.02 * (1 - 1.0 / m.N);
  const double sigma = std::sqrt((4 * 1.0 * K * 0.02 + 2 * std::pow(K * 0.02, 2)) / (3.0 * m.N));
  std::printf("T_tr %.4f expected %.4f +- %.4f\n", s.T_tr(), expect, sigma);
  EXPECT_NEAR(s.T_tr(), expect, 5 * sigma);
  double p[3] = {0, 0, 0};
  const auto vx = s.vx(), vy = s.vy(), vz = s.vz();
  for (std::size_t i = 0; i < vx.size(); ++i) p[0] += vx[i], p[1] += vy[i], p[2] += vz[i];
  for (double c : p) EXPECT_NEAR(c, 0.0, 1e-9);
}

// Rotational driving: the energy books are exact (E = E0 + injected - dissipated), the mean
// dissipation rate per sphere equals the injection (3/2) H_dr, and R at r_t = 1 near A/B.
TEST(Spheres, RotationalDrivingBalancesInjectionAndDissipation) {
  Model m;
  m.dimension = 3;
  m.N = 1000;
  m.volume_fraction = 0.2;
  m.r = 0.5;
  m.r_t = 1.0;
  m.tc = 1e-5;
  const laws3::MeanField mf(m.r, m.r_t, m.q, m.volume_fraction);
  const double H = 10.0;
  m.rotational = Driving{10.0, H / 10.0};
  Simulation s(m, 5, 0);
  const double E0 = s.kinetic_energy();
  s.advance(10.0);
  const double t1 = s.time(), d1 = s.counters().dissipated;
  double worst = 0, Tsum = 0, Rsum = 0;
  const int blocks = 20;
  for (int b = 1; b <= blocks; ++b) {
    s.advance(t1 + b * 5.0);
    worst = std::max(
        worst,
        std::abs(s.kinetic_energy() / (E0 + s.counters().injected - s.counters().dissipated) - 1));
    Tsum += s.T_tr();
    Rsum += s.T_rot() / s.T_tr();
  }
  const double ratio = (s.counters().dissipated - d1) / (m.N * (s.time() - t1)) / (1.5 * H);
  std::printf("dissipation/(3/2 H_dr) %.4f; books max rel err %.1e; R %.4f mean field A/B %.4f\n",
              ratio, worst, Rsum / blocks, mf.R_steady());
  EXPECT_NEAR(ratio, 1.0, 0.02);
  EXPECT_LT(worst, 1e-9);
  EXPECT_NEAR(Rsum / blocks / mf.R_steady(), 1.0, 0.1);
}

// A run saved and resumed gives the same bytes as one that never stopped.
TEST(Spheres, CheckpointResumeIsBitIdentical) {
  Model m;
  m.dimension = 3;
  m.N = 300;
  m.volume_fraction = 0.3;
  m.r = 0.7;
  m.r_t = 0.4;
  m.tc = 1e-4;
  m.rotational = Driving{20.0, 0.1};
  m.translational = Driving{5.0, 0.05};
  Simulation a(m, 21, 3), b(m, 21, 3);
  a.advance(2.0);
  std::vector<std::byte> mid;
  a.save(mid);
  Simulation c = Simulation::load(mid);
  a.advance(4.0);
  c.advance(4.0);
  b.advance(4.0);
  std::vector<std::byte> sa, sb, sc;
  a.save(sa);
  b.save(sb);
  c.save(sc);
  EXPECT_GT(a.counters().collisions, 1000u);
  EXPECT_EQ(sa, sb);
  EXPECT_EQ(sa, sc);
  EXPECT_EQ(c.dimension(), 3);
  // A 3D checkpoint is not a 2D one.
  EXPECT_THROW(load_checkpoint(sa), std::runtime_error);
}

// The memory estimate of spheres, from the model alone, covers what the engine holds (at
// N = 30000, where the fixed calendar buckets no longer dominate) without doubling it.
TEST(Spheres, MemoryEstimateCoversTheEngine) {
  for (int N : {30000}) {
    Model m;
    m.dimension = 3;
    m.N = N;
    m.volume_fraction = 0.3;
    m.r_t = 0.5;
    m.tc = 1e-5;
    Simulation s(m, 1, 0);
    s.advance(1e9, 5ull * N);
    const double held = static_cast<double>(s.stats().state_bytes);
    const double est = static_cast<double>(estimate_memory(m).resident);
    std::printf("N %d: engine holds %.0f bytes/sphere, estimate %.0f\n", N, held / N, est / N);
    EXPECT_GT(est, held);
    EXPECT_LT(est, 1.4 * held);
  }
}

namespace {

// Renumbering by cell (from N = kRenumberMinN on, at the start and at every re-basing) moves
// each sphere's record and all three of its spin components together: smooth spheres
// (r_t = -1) whose spins are never kicked keep, by stable id, exactly the spin they started
// with. (A renumbering that moved one spin value per sphere mixed components across spheres.)
TEST(SpheresLaws, RenumberingKeepsEverySpheresSpinWithIt) {
  Model m;
  m.dimension = 3;
  m.N = roughgas::engine::kRenumberMinN;
  m.volume_fraction = 0.1;
  m.r = 1.0;
  m.r_t = -1.0;
  m.rotational = Driving{1e-9, 1.0};  // spins exist; the first kick would come at t = 1e9
  Simulation s(m, 5, 0);
  Snapshot a, b;
  s.snapshot(a);
  const auto before = s.stats().renumbers;
  s.advance(1e9, 40ull * m.N);  // beyond one re-basing (every 32 N + 4096 events)
  ASSERT_GT(s.stats().renumbers, before);
  s.snapshot(b);
  ASSERT_EQ(a.omega.size(), 3u * m.N);
  std::vector<std::size_t> where(static_cast<std::size_t>(m.N));
  for (std::size_t k = 0; k < b.id.size(); ++k) where[static_cast<std::size_t>(b.id[k])] = k;
  int moved = 0;
  for (std::size_t k = 0; k < a.id.size(); ++k) {
    const std::size_t j = where[static_cast<std::size_t>(a.id[k])];
    for (std::size_t c = 0; c < 3; ++c) moved += a.omega[3 * k + c] != b.omega[3 * j + c];
  }
  EXPECT_EQ(moved, 0);
}

}  // namespace
