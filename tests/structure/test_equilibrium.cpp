// Elastic smooth disks at nu = 0.34 are equilibrium hard disks: the laws the structure
// observables must reproduce (values computed here from the formulas, independently of
// structure/hard_disks.hpp).
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <numeric>
#include <vector>

#include "engine/simulation.hpp"
#include "structure/observables.hpp"

namespace roughgas::structure {
namespace {

constexpr double kNu = 0.34;
const double kGHenderson = (1 - 7 * kNu / 16) / ((1 - kNu) * (1 - kNu));  // 1.9542
double kS0() {  // 1 / (Z + nu dZ/dnu), Z = (1 + nu^2/8)/(1 - nu)^2: 0.2086
  const auto Z = [](double n) { return (1 + n * n / 8) / ((1 - n) * (1 - n)); };
  const double h = 1e-6, dZ = (Z(kNu + h) - Z(kNu - h)) / (2 * h);
  return 1 / (Z(kNu) + kNu * dZ);
}

engine::Model elastic(int N) {
  engine::Model m;
  m.N = N;
  m.area_fraction = kNu;
  m.r = 1.0;
  m.r_t = -1.0;
  return m;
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

// Runs N elastic disks past equilibration, then `snapshots` snapshots `gap` collisions per
// particle apart, feeding `d` exactly as the replica runner does (extra stops included).
struct Gas {
  engine::Simulation sim;
  double rate = 0;  // measured collisions per particle per unit time
  engine::Snapshot snap;
  Gas(int N, std::uint64_t seed, double equilibrate) : sim(elastic(N), seed, 0) {
    sim.advance(std::numeric_limits<double>::infinity(),
                static_cast<std::uint64_t>(equilibrate * N / 2));
    rate = 2.0 * static_cast<double>(sim.counters().collisions) / (N * sim.time());
  }
  void sample(StructureData& d, const Requests& q, int snapshots, double gap) {
    const double t0 = sim.time(), dt = gap / rate;
    d.start(q, sim.model().box_length(), rate, sim.T_tr(), t0);
    if (d.coll) sim.log_collisions(&d.coll->log());
    for (int k = 0; k < snapshots; ++k) {
      const double ts = t0 + k * dt;
      for (;;) {
        const double stop = d.next_stop();
        if (!(stop < ts)) break;
        sim.advance(stop);
        sim.snapshot(snap);
        d.at_stop(snap);
      }
      sim.advance(ts);
      sim.snapshot(snap);
      d.add_snapshot(snap);
    }
    sim.log_collisions(nullptr);
    d.finish();
  }
};

TEST(Equilibrium, ContactValueOfGIsHendersons) {
  Gas run(4000, 11, 50);
  StructureData d;
  Requests q;
  q.on.set(Observable::structure, true);
  run.sample(d, q, 300, 1.0);
  const auto& c = d.g->contact_series();
  const double g = mean(c), e = sem(c);
  std::printf("g(2a) = %.4f +- %.4f (Henderson %.4f)\n", g, e, kGHenderson);
  EXPECT_NEAR(g, kGHenderson, 0.02 * kGHenderson);
  EXPECT_LT(e, 0.01 * kGHenderson);  // the statistics can resolve the 2 %
  // Far from contact g(r) -> 1 (r in [9, 10): four diameters out).
  const auto& curve = d.g->curve();
  double far = 0;
  for (std::size_t k = curve.bins() - 50; k < curve.bins(); ++k) far += curve.mean(k) / 50;
  EXPECT_NEAR(far, 1.0, 0.02);
}

TEST(Equilibrium, StructureFactorAtSmallKIsTheCompressibility) {
  // Density modes at k ~ 2 pi / L relax by sound over ~ L / c: snapshots 15 collisions per
  // particle apart are close to independent. The four smallest shells (|m|^2 <= 4, k a < 0.13)
  // average to S(k -> 0) within the O(k^2) rise.
  Gas run(1000, 12, 50);
  StructureData d;
  Requests q;
  q.on.set(Observable::structure, true);
  run.sample(d, q, 400, 15.0);
  const auto& S = *d.S;
  ASSERT_EQ(S.shell_m2()[0], 1);
  std::vector<double> low;  // per snapshot, shells |m|^2 = 1, 2, 4 weighted by their vectors
  // Per-snapshot values are not kept per shell, so use the shell means and the k_min series.
  const double s1 = S.curve().mean(0), s2 = S.curve().mean(1), s4 = S.curve().mean(2);
  const double s_low = (2 * s1 + 2 * s2 + 2 * s4) / 6;
  const double e1 = S.curve().se(0);
  std::printf("S(k_min) = %.4f +- %.4f, S(|m|^2<=4) = %.4f; Henderson S(0) = %.4f\n", s1, e1, s_low,
              kS0());
  EXPECT_NEAR(s_low, kS0(), 0.06 * kS0());
  EXPECT_NEAR(s1, kS0(), std::max(0.06 * kS0(), 3 * e1));
  // The k_min series is shell 1.
  EXPECT_NEAR(mean(S.kmin_series()), s1, 1e-12);
  // Number fluctuations in the largest sub-boxes approach S(0) (1 - l^2/L^2) from above
  // (surface terms); in the smallest (l = 2 diameters) they are far below 1 and above S(0).
  const auto& nf = *d.nf;
  const double big = nf.curve().mean(0);  // m = 2
  EXPECT_GT(big, 0.5 * kS0() * 0.75);
  EXPECT_LT(big, 1.6 * kS0());
}

TEST(Equilibrium, VelocitiesOfDistinctDisksAreUncorrelated) {
  Gas run(2000, 13, 50);
  StructureData d;
  Requests q;
  q.on = q.on.with(Observable::velocity_correlations);
  run.sample(d, q, 200, 5.0);
  const auto& v = *d.vcorr;
  const double offset = -1.0 / (2000 - 1);  // fixed total momentum
  double chi2 = 0, zmax = 0;
  int n = 0;
  for (const BinnedSeries* b : {&v.longitudinal(), &v.transverse()}) {
    for (std::size_t k = 0; k < b->bins(); ++k) {
      const double z = (b->mean(k) - offset) / b->se(k);
      chi2 += z * z;
      zmax = std::max(zmax, std::abs(z));
      ++n;
    }
  }
  std::printf("velocity correlations: chi2/ndf = %.3f over %d bins, max |z| = %.2f\n", chi2 / n, n,
              zmax);
  EXPECT_LT(chi2 / n, 1.5);
  EXPECT_LT(zmax, 5.0);
  EXPECT_EQ(v.spin().n, 0u);  // no rotation, no spin correlation
}

TEST(Equilibrium, VelocityAutocorrelationStartsAtTAndDecaysAtTheEnskogRate) {
  Gas run(2000, 14, 50);
  StructureData d;
  Requests q;
  q.on.set(Observable::autocorrelation, true);
  run.sample(d, q, 120, 4.0);
  const auto& a = *d.acf;
  ASSERT_GE(a.velocity().n, 10u);
  const double T = run.sim.T_tr();  // elastic: conserved
  EXPECT_NEAR(a.velocity().mean(0), T, 1e-9 * T);
  // Initial decay: slope of ln C over the lags up to tau_free / 4 against the Enskog rate
  // 4/sqrt(pi) nu g sqrt(T) with Henderson's g.
  const double omega_E = 4 / std::sqrt(std::numbers::pi) * kNu * kGHenderson * std::sqrt(T);
  double st = 0, sy = 0, stt = 0, sty = 0;
  for (int k = 0; k <= 4; ++k) {
    const double t = a.lags()[static_cast<std::size_t>(k)];
    const double y =
        std::log(a.velocity().mean(static_cast<std::size_t>(k)) / a.velocity().mean(0));
    st += t, sy += y, stt += t * t, sty += t * y;
  }
  const double slope = (5 * sty - st * sy) / (5 * stt - st * st);
  std::printf("VACF initial decay rate %.4f, Enskog %.4f, measured collision rate %.4f\n", -slope,
              omega_E, run.rate);
  EXPECT_NEAR(-slope, omega_E, 0.05 * omega_E);
  // And it decays: by 32 mean free times it is below 5 % of T.
  EXPECT_LT(a.velocity().mean(a.lags().size() - 1), 0.05 * T);
}

TEST(Equilibrium, MolecularChaosHoldsAtContactWhereElastic) {
  Gas run(2000, 15, 50);
  StructureData d;
  Requests q;
  q.on.set(Observable::structure, true);
  q.on.set(Observable::collisions, true);
  const auto c0 = run.sim.counters().collisions;
  const double t0 = run.sim.time();
  run.sample(d, q, 200, 2.0);
  const auto& c = *d.coll;
  const double T = run.sim.T_tr();
  const double un = c.log().sum / static_cast<double>(c.log().n);
  const double un2 = c.log().sum2 / static_cast<double>(c.log().n);
  EXPECT_EQ(c.log().n, run.sim.counters().collisions - c0);
  EXPECT_NEAR(un, std::sqrt(std::numbers::pi * T), 0.01 * std::sqrt(std::numbers::pi * T));
  EXPECT_NEAR(un2, 4 * T, 0.02 * 4 * T);
  // The collision-weighted density of u_n is u exp(-u^2/4T) / 2T: check it bin by bin where
  // bins hold > 100 counts.
  const double w = c.log().bin_width;
  const double total = static_cast<double>(c.log().n);
  double chi2 = 0;
  int nb = 0;
  for (std::size_t k = 0; k < c.log().counts.size(); ++k) {
    const double lo = k * w, hi = lo + w;
    const double p = std::exp(-lo * lo / (4 * T)) - std::exp(-hi * hi / (4 * T));
    const double expect = total * p;
    if (expect < 100) continue;
    const double o = static_cast<double>(c.log().counts[k]);
    chi2 += (o - expect) * (o - expect) / expect;
    ++nb;
  }
  std::printf("u_n: <u> = %.4f (chaos %.4f), <u^2> = %.4f (4T = %.4f), chi2/ndf = %.2f/%d\n", un,
              std::sqrt(std::numbers::pi * T), un2, 4 * T, chi2, nb);
  EXPECT_LT(chi2 / nb, 2.0);
  // The collision rate is the Enskog rate with the measured contact value.
  const double rate = 2.0 * static_cast<double>(run.sim.counters().collisions - c0) /
                      (2000 * (run.sim.time() - t0));
  const double g = mean(d.g->contact_series());
  const double enskog = 4 / std::sqrt(std::numbers::pi) * kNu * g * std::sqrt(T);
  std::printf("rate %.4f, Enskog with measured g(2a) = %.4f: %.4f\n", rate, g, enskog);
  EXPECT_NEAR(rate, enskog, 0.02 * enskog);
}

}  // namespace
}  // namespace roughgas::structure
