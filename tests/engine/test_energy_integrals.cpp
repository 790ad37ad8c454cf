// Exact time integrals of the kinetic energies (Counters::E_tr_dt, E_rot_dt) against laws:
// constant energy integrates to E t, a driven gas's integral is the limit of Riemann sums of
// E(t), the running energies stay the O(N) sums, and splitting or checkpointing a run changes
// no bit of them.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <vector>

#include "engine/simulation.hpp"
#include "physics_laws.hpp"

using namespace roughgas::engine;

namespace {

double E_tr(const Simulation& s) {
  return s.model().N * s.T_tr();
}
double E_rot(const Simulation& s) {
  return 0.5 * s.model().N * s.T_rot();
}

Model driven_model(double f_dr) {
  Model m;
  m.N = 500;
  m.area_fraction = 0.3;
  m.r = 0.5;
  m.r_t = 1.0;
  m.tc = 1e-5;
  const laws::MeanField mf(m.r, m.r_t, m.q, m.area_fraction);
  const double H = mf.G * mf.Gamma();  // T_rot = 1 in mean field
  m.rotational = Driving{f_dr, H / f_dr};
  m.T_rot0 = mf.T_rot_steady(H);
  m.T_tr0 = m.T_rot0 / mf.R_steady();
  return m;
}

bool same_bits(double a, double b) {
  return std::memcmp(&a, &b, sizeof a) == 0;
}

// Elastic disks conserve energy: the integral is E t. Smooth: all of it translational;
// rough (r = 1, r_t = 1 conserves energy too): tr and rot exchange energy, the sum is E t.
TEST(EnergyIntegrals, ConstantEnergyIntegratesToEnergyTimesTime) {
  for (double rt : {-1.0, 1.0}) {
    Model m;
    m.N = 1000;
    m.area_fraction = 0.3;
    m.r = 1.0;
    m.r_t = rt;
    Simulation s(m, 3, 0);
    const double E = s.kinetic_energy();
    for (double t : {0.5, 3.0, 20.0, 200.0}) {  // 200: several re-basings
      s.advance(t);
      const auto& c = s.counters();
      ASSERT_GT(c.collisions, 0u);
      EXPECT_NEAR((c.E_tr_dt + c.E_rot_dt) / (E * t), 1.0, 1e-11) << "r_t " << rt << " t " << t;
      if (rt == -1.0) {
        EXPECT_EQ(c.E_rot_dt, 0.0);
      } else {
        EXPECT_GT(c.E_rot_dt, 0.0);
      }
    }
    EXPECT_GT(s.stats().rebases, 2u);
  }
}

// A driven inelastic gas: E(t) jumps at every collision and kick. The integral is the limit of
// Riemann sums of E sampled (by O(N) sums) on a fine grid; with step h the sum's error is at
// most h times the total variation of E, so it must agree within that bound.
TEST(EnergyIntegrals, DrivenGasIntegralIsTheRiemannLimit) {
  const Model m = driven_model(7.0);
  Simulation s(m, 9, 0);
  s.advance(2.0);
  const double t0 = s.time();
  const double I_tr0 = s.counters().E_tr_dt, I_rot0 = s.counters().E_rot_dt;
  const double h = 1e-3, span = 4.0;
  const int steps = static_cast<int>(span / h);
  double sum_tr = 0, sum_rot = 0, var_tr = 0, var_rot = 0;
  double prev_tr = E_tr(s), prev_rot = E_rot(s);
  for (int k = 1; k <= steps; ++k) {
    // Left Riemann sum: E on [t_{k-1}, t_k) taken at t_{k-1}.
    sum_tr += prev_tr * h;
    sum_rot += prev_rot * h;
    s.advance(t0 + k * h);
    const double a = E_tr(s), b = E_rot(s);
    var_tr += std::abs(a - prev_tr);
    var_rot += std::abs(b - prev_rot);
    prev_tr = a;
    prev_rot = b;
  }
  const double I_tr = s.counters().E_tr_dt - I_tr0, I_rot = s.counters().E_rot_dt - I_rot0;
  std::printf(
      "over %.1f: int E_tr dt %.6f (Riemann %.6f, bound %.2e), int E_rot dt %.6f "
      "(Riemann %.6f, bound %.2e)\n",
      span, I_tr, sum_tr, h * var_tr, I_rot, sum_rot, h * var_rot);
  EXPECT_GT(var_rot, 0.0);
  EXPECT_LE(std::abs(I_tr - sum_tr), h * var_tr + 1e-9 * I_tr);
  EXPECT_LE(std::abs(I_rot - sum_rot), h * var_rot + 1e-9 * I_rot);
  // And the bound is not vacuous: it is a small fraction of the integral.
  EXPECT_LT(h * var_tr, 0.02 * I_tr);
  EXPECT_LT(h * var_rot, 0.02 * I_rot);
}

// The running energies are the O(N) sums (before and after re-basings), and energy balance
// E(t) = E(0) + injected - dissipated still closes.
TEST(EnergyIntegrals, RunningEnergiesAreTheSums) {
  const Model m = driven_model(3.0);
  Simulation s(m, 4, 0);
  const double E0 = s.kinetic_energy();
  double worst = 0, worst_balance = 0;
  for (int k = 1; k <= 60; ++k) {
    s.advance(2.0 * k);
    const auto st = s.stats();
    worst = std::max({worst, std::abs(st.E_tr / E_tr(s) - 1), std::abs(st.E_rot / E_rot(s) - 1)});
    const auto& c = s.counters();
    worst_balance = std::max(worst_balance,
                             std::abs(s.kinetic_energy() / (E0 + c.injected - c.dissipated) - 1));
  }
  std::printf("running vs O(N) energies: max rel diff %.2e; balance %.2e; %llu re-basings\n", worst,
              worst_balance, static_cast<unsigned long long>(s.stats().rebases));
  EXPECT_GT(s.stats().rebases, 1u);
  EXPECT_LT(worst, 1e-11);
  EXPECT_LT(worst_balance, 1e-10);
}

// Splitting a run into advance calls (by time or by work limit) or through a checkpoint gives
// the same integrals bit for bit.
TEST(EnergyIntegrals, SplittingAndCheckpointsKeepTheBits) {
  const Model m = driven_model(40.0);
  Simulation whole(m, 6, 1);
  whole.advance(8.0);
  Simulation parts(m, 6, 1);
  for (int k = 1; k <= 13; ++k) parts.advance(8.0 * k / 13.0);
  Simulation chunks(m, 6, 1);
  while (chunks.advance(4.0, UINT64_MAX, 997) == AdvanceStatus::work_limit) {
  }
  std::vector<std::byte> bytes;
  chunks.save(bytes);
  Simulation restored = Simulation::load(bytes);
  while (restored.advance(8.0, UINT64_MAX, 1313) == AdvanceStatus::work_limit) {
  }
  for (const Simulation* s : {&parts, &restored}) {
    EXPECT_TRUE(same_bits(s->counters().E_tr_dt, whole.counters().E_tr_dt));
    EXPECT_TRUE(same_bits(s->counters().E_rot_dt, whole.counters().E_rot_dt));
    EXPECT_EQ(s->counters().collisions, whole.counters().collisions);
  }
}

}  // namespace
