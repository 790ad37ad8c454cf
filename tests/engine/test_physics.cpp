// The engine against physical laws (docs/physics.md): Enskog rate, Maxwellian, energy balance,
// Haff's law, decoupled spin heating, hard inelastic cases.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <vector>

#include "engine/simulation.hpp"
#include "physics_laws.hpp"

using namespace roughgas::engine;

namespace {

struct MeanErr {
  double mean, err;
};
MeanErr mean_err(const std::vector<double>& v) {
  double m = 0;
  for (double x : v) m += x;
  m /= v.size();
  double s = 0;
  for (double x : v) s += (x - m) * (x - m);
  return {m, std::sqrt(s / (v.size() - 1) / v.size())};
}

double kurtosis(std::span<const double> v) {
  double m2 = 0, m4 = 0;
  for (double x : v) {
    m2 += x * x;
    m4 += x * x * x * x;
  }
  m2 /= v.size();
  m4 /= v.size();
  return m4 / (m2 * m2);
}

// Elastic smooth disks at nu = 0.34: Enskog rate, Maxwellian kurtosis, energy, no overlap.
TEST(Physics, ElasticEnskogRateMaxwellEnergy) {
  Model m;
  m.N = 2000;
  m.area_fraction = 0.34;
  Simulation s(m, 42, 0);
  s.advance(1e9, 100000);  // melt the random start (50 collisions per particle)
  const double E0 = s.kinetic_energy();
  const double T = s.T_tr();
  const int blocks = 40;
  const std::uint64_t per_block = 100000;
  std::vector<double> rate, kurt;
  double max_drift = 0;
  for (int b = 0; b < blocks; ++b) {
    const double t0 = s.time();
    const auto c0 = s.counters().collisions;
    s.advance(1e9, c0 + per_block);
    const double dt = s.time() - t0;
    rate.push_back(2.0 * per_block / (m.N * dt) / std::sqrt(T));
    kurt.push_back(0.5 * (kurtosis(s.vx()) + kurtosis(s.vy())));
    max_drift = std::max(max_drift, std::abs(s.kinetic_energy() / E0 - 1.0));
    ASSERT_GE(s.min_gap(), -1e-9);
  }
  const auto r = mean_err(rate), k = mean_err(kurt);
  std::printf(
      "Enskog ratio %.5f +- %.5f (%.3f %%), theory %.5f; kurtosis %.4f +- %.4f; "
      "max energy drift %.2e over %llu collisions\n",
      r.mean, r.err, 100 * r.err / r.mean, laws::enskog(0.34), k.mean, k.err, max_drift,
      static_cast<unsigned long long>(blocks * per_block));
  EXPECT_LT(r.err / r.mean, 0.0015);
  EXPECT_GT(r.mean, 1.495 - 2 * r.err);
  EXPECT_LT(r.mean, 1.500 + 2 * r.err);
  EXPECT_NEAR(k.mean, 3.0, 4 * k.err + 0.01);
  EXPECT_LT(max_drift, 1e-10);
}

// Driven steady state: mean dissipation rate per particle = H_dr / 2 (exact energy balance).
// The injection itself is random (the cross term 2 omega xi); N W must be large enough.
TEST(Physics, DrivenSteadyStateEnergyBalance) {
  for (double r : {0.5, 0.1}) {
    Model m;
    m.N = 2000;
    m.area_fraction = 0.34;
    m.r = r;
    m.r_t = 1.0;
    m.tc = 1e-5;
    const laws::MeanField mf(m.r, m.r_t, m.q, m.area_fraction);
    const double f = 1.5;
    const double H = mf.G * mf.Gamma();  // gives T_rot = 1 in mean field
    m.rotational = Driving{f, H / f};
    m.T_rot0 = mf.T_rot_steady(H);
    m.T_tr0 = m.T_rot0 / mf.R_steady();
    Simulation s(m, 5, 0);
    const double E0 = s.kinetic_energy();
    s.advance(20.0);  // relax to the true steady state
    const double t1 = s.time(), d1 = s.counters().dissipated;
    const int blocks = 20;
    const double W = 50.0;
    std::vector<double> block_rate;
    double worst_identity = 0;
    for (int b = 1; b <= blocks; ++b) {
      const double d0 = s.counters().dissipated;
      s.advance(t1 + b * W);
      block_rate.push_back((s.counters().dissipated - d0) / (m.N * W) / (H / 2));
      const double identity = E0 + s.counters().injected - s.counters().dissipated;
      worst_identity = std::max(worst_identity, std::abs(s.kinetic_energy() / identity - 1));
    }
    const double ratio = (s.counters().dissipated - d1) / (m.N * blocks * W) / (H / 2);
    const auto be = mean_err(block_rate);
    std::printf(
        "r=%.1f: dissipation rate / (H_dr/2) = %.4f +- %.4f over %.0f time units; "
        "T_tr %.3f T_rot %.3f; energy identity max rel err %.2e; TC fraction %.4f\n",
        r, ratio, be.err, blocks * W, s.T_tr(), s.T_rot(), worst_identity,
        double(s.counters().tc_collisions) / s.counters().collisions);
    EXPECT_NEAR(ratio, 1.0, 0.01);
    EXPECT_LT(worst_identity, 1e-9);
    EXPECT_GE(s.min_gap(), -1e-9);
  }
}

// r_t = -1: rotation decouples exactly; each kick raises T_rot by T_dr on average.
TEST(Physics, SmoothSpinsHeatLinearly) {
  Model m;
  m.N = 1000;
  m.area_fraction = 0.34;
  m.r = 0.8;
  m.r_t = -1.0;
  m.rotational = Driving{2.0, 0.05};
  m.T_rot0 = 1.0;
  Simulation s(m, 8, 0);
  const double Tr0 = s.T_rot(), E0 = s.kinetic_energy();
  const int K = 400;
  s.advance((K + 0.5) / m.rotational->f_dr);
  ASSERT_EQ(s.counters().kicks, static_cast<std::uint64_t>(K));
  const double Tdr = m.rotational->T_dr;
  const double expect = K * Tdr;  // = H_dr t at the kick instants
  const double sigma = std::sqrt((4 * Tr0 * K * Tdr + 2 * std::pow(K * Tdr, 2)) / m.N);
  const double rise = s.T_rot() - Tr0;
  std::printf("T_rot rise %.4f, expected %.4f +- %.4f (T_tr cooled to %.3f)\n", rise, expect, sigma,
              s.T_tr());
  EXPECT_NEAR(rise, expect, 5 * sigma);
  // Spins never couple: injected energy is exactly the rotational energy gained.
  EXPECT_NEAR(s.counters().injected, 0.5 * m.N * (s.T_rot() - Tr0), 1e-9 * m.N);
  EXPECT_NEAR(s.kinetic_energy(), E0 + s.counters().injected - s.counters().dissipated, 1e-9 * E0);
}

// Free cooling of rough disks from the HCS ratio: Haff's law and R = R_HCS, early times.
// (The random start has a lower contact value than equilibrium for the first collision or so,
// which is why the comparison starts at t = 0.1 tau.)
TEST(Physics, HaffLawAndHcsRatio) {
  Model m;
  m.N = 20000;
  m.area_fraction = 0.34;
  m.r = 0.9;
  m.r_t = 1.0;
  const laws::MeanField mf(m.r, m.r_t, m.q, m.area_fraction);
  m.T_tr0 = 1.0;
  m.T_rot0 = mf.R_hcs();
  Simulation s(m, 13, 0);
  const double tau = 1.0 / mf.inv_tau(1.0);
  for (double frac : {0.1, 0.25, 0.5}) {
    s.advance(frac * tau);
    const double haff = 1.0 / std::pow(1 + frac, 2);
    const double R = s.T_rot() / s.T_tr();
    std::printf(
        "t/tau=%.2f (%.1f coll/particle): T_tr %.4f Haff %.4f (ratio %.4f); R %.4f "
        "R_HCS %.4f\n",
        frac, 2.0 * s.counters().collisions / m.N, s.T_tr(), haff, s.T_tr() / haff, R, mf.R_hcs());
    EXPECT_NEAR(s.T_tr() / haff, 1.0, 0.02);
    EXPECT_NEAR(R / mf.R_hcs(), 1.0, 0.03);
  }
}

// r = 1e-4 with the TC model: runs at normal speed, no collapse; report the TC fraction.
TEST(Physics, TinyRestitutionWithTc) {
  Model m;
  m.N = 1000;
  m.area_fraction = 0.34;
  m.r = 1e-4;
  m.r_t = 1.0;
  m.tc = 1e-5;
  const laws::MeanField mf(m.r, m.r_t, m.q, m.area_fraction);
  const double f = 1.5, H = mf.G * mf.Gamma();
  m.rotational = Driving{f, H / f};
  m.T_rot0 = 1.0;
  m.T_tr0 = 1.0 / mf.R_steady();
  Simulation s(m, 21, 0);
  const auto t0 = std::chrono::steady_clock::now();
  const auto st = s.advance(1e9, 300000);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const auto& c = s.counters();
  std::printf(
      "r=1e-4 tc=1e-5: status %d, %llu collisions in %.2f s, TC fraction %.4f, R %.3f "
      "(mean field %.3f)\n",
      static_cast<int>(st), static_cast<unsigned long long>(c.collisions), wall,
      double(c.tc_collisions) / c.collisions, s.T_rot() / s.T_tr(), mf.R_steady());
  EXPECT_EQ(st, AdvanceStatus::collision_limit);
  EXPECT_GT(c.tc_collisions, 0u);
  EXPECT_GE(s.min_gap(), -1e-9);
}

// r = 1e-4 without TC: must either finish or report collapse, within bounded time.
TEST(Physics, TinyRestitutionWithoutTcTerminates) {
  Model m;
  m.N = 1000;
  m.area_fraction = 0.34;
  m.r = 1e-4;
  m.r_t = 1.0;
  m.rotational = Driving{1.5, 0.2};
  Simulation s(m, 21, 0);
  const auto t0 = std::chrono::steady_clock::now();
  AdvanceStatus st = AdvanceStatus::reached_time;
  int collapses = 0;
  for (int k = 0; k < 20 && s.counters().collisions < 300000; ++k) {
    st = s.advance(1e9, 300000);
    if (st == AdvanceStatus::collapse)
      ++collapses;
    else
      break;
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("r=1e-4 tc=0: last status %d, %d collapse reports, %llu collisions, t=%.3f, %.2f s\n",
              static_cast<int>(st), collapses,
              static_cast<unsigned long long>(s.counters().collisions), s.time(), wall);
  EXPECT_TRUE(st == AdvanceStatus::collapse || st == AdvanceStatus::collision_limit);
  EXPECT_LT(s.time(), 1e9);
}

}  // namespace

namespace {

// Smooth disks at r = 1e-4 without TC collapse within a fraction of a mean free time: the
// guard must report it after a few thousand collisions, and keep reporting it, never hang.
TEST(Physics, GenuineCollapseIsReportedQuickly) {
  Model m;
  m.N = 1000;
  m.area_fraction = 0.34;
  m.r = 1e-4;
  m.r_t = -1.0;
  Simulation s(m, 1, 0);
  const auto st = s.advance(100.0, 1000000);
  std::printf("smooth r=1e-4 tc=0: status %d after %llu collisions at t=%.6f\n",
              static_cast<int>(st), static_cast<unsigned long long>(s.counters().collisions),
              s.time());
  EXPECT_EQ(st, AdvanceStatus::collapse);
  EXPECT_LT(s.counters().collisions, 20000u);
  EXPECT_LT(s.time(), 100.0);
  const auto c = s.counters().collisions;
  EXPECT_EQ(s.advance(100.0, 1000000), AdvanceStatus::collapse);
  EXPECT_LE(s.counters().collisions, c + 1000);
  EXPECT_GE(s.min_gap(), -1e-9);
}

}  // namespace
