// Laws of the mean squared displacement (structure/msd.hpp) in whole replicas: ballistic
// flight MSD = 2 T t^2 at t << tau_free, Einstein diffusion MSD = 4 D t at t >> tau_free with
// D near Enskog's D_E = sqrt(pi T)/(4 nu g) for elastic smooth disks at low density (the 2D
// long-time tail puts D a few percent above it), and D = D_E / (eta_n + eta_t/2) for
// inelastic rough disks (first order, docs/physics.md).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <vector>

#include "engine/model.hpp"
#include "ensemble/replica.hpp"
#include "structure/hard_disks.hpp"

namespace roughgas {
namespace {

Scene elastic_gas(int N, double nu, double sample, std::uint64_t seed) {
  Scene s;
  s.name = "msd";
  s.model.N = N;
  s.model.area_fraction = nu;
  s.model.r = 1.0;
  s.model.r_t = -1.0;
  s.model.T_tr0 = 1.0;
  s.run.replicas = 1;
  s.run.seed = seed;
  s.run.equilibrate = 20;
  s.run.sample = sample;
  s.run.samples = 400;
  s.observe.hist_omega = s.observe.hist_v = false;
  s.observe.snapshot = false;
  s.observe.observables = structure::ObservableSet{}.with(structure::Observable::msd);
  return s;
}

ReplicaResult run_replica(const Scene& s, int index) {
  ReplicaRun run(s, index);
  EXPECT_TRUE(run.run(nullptr, nullptr));
  return run.result();
}

// Per replica: D from its mean MSD curve over the Einstein window.
double replica_D(const ReplicaResult& r) {
  const auto& m = *r.structure.msd;
  std::vector<double> mean(m.curve().bins());
  for (std::size_t k = 0; k < mean.size(); ++k) mean[k] = m.curve().mean(k);
  return structure::einstein_D(m.lags(), mean,
                               structure::MeanSquaredDisplacement::kFitFrom * m.tau_free(),
                               structure::MeanSquaredDisplacement::kFitTo * m.tau_free());
}

struct MeanError {
  double mean = 0, error = 0;
};
MeanError mean_error(const std::vector<double>& v) {
  MeanError out;
  for (double x : v) out.mean += x;
  out.mean /= static_cast<double>(v.size());
  double s2 = 0;
  for (double x : v) s2 += (x - out.mean) * (x - out.mean);
  out.error = std::sqrt(s2 / (v.size() - 1.0) / static_cast<double>(v.size()));
  return out;
}

// Elastic smooth disks keep T_tr = T_tr0 = 1 exactly; at t = tau/64 the ballistic law
// <|dr|^2> = <v^2> t^2 = 2 T t^2 holds to 1 - t/(3 tau_v) ~ 0.995 (tau_v ~ tau_free).
TEST(MsdLaws, BallisticMsdIsTwoTTimesTSquaredAtShortTimes) {
  const Scene s = elastic_gas(400, 0.2, 300, 7);
  const auto r = run_replica(s, 0);
  ASSERT_TRUE(r.structure.msd);
  const auto& m = *r.structure.msd;
  ASSERT_GT(m.curve().n, 2u);
  EXPECT_EQ(m.curve().mean(0), 0.0);  // lag 0
  for (std::size_t k : {std::size_t{1}, std::size_t{2}}) {
    const double t = m.lags()[k], ratio = m.curve().mean(k) / (2.0 * 1.0 * t * t);
    const double expect = 1.0 - t / (3.0 * m.tau_free());
    std::printf("t = %.4g tau_free: MSD / (2 T t^2) = %.5f (expected ~%.4f)\n", t / m.tau_free(),
                ratio, expect);
    EXPECT_NEAR(ratio, expect, 0.01);
  }
  // And at long times it is no longer ballistic: far below 2 T t^2 at 64 tau_free.
  const std::size_t last = m.lags().size() - 1;
  const double t = m.lags()[last];
  EXPECT_LT(m.curve().mean(last), 0.1 * 2.0 * t * t);
}

// nu = 0.05: D over D_E = sqrt(pi T)/(4 nu g_H). Kinetic theory's first approximation is
// exact to ~1 % here at short times; the 2D velocity autocorrelation's long-time tail
// (C(t) ~ 1/t) adds a few percent at t = 16..64 tau_free. Replicas: 6 of N = 400.
TEST(MsdLaws, ElasticDiskSelfDiffusionIsEnskogsAtLowDensity) {
  const double nu = 0.05;
  const Scene s = elastic_gas(400, nu, 1200, 11);
  std::vector<double> D;
  for (int i = 0; i < 6; ++i) D.push_back(replica_D(run_replica(s, i)));
  const auto d = mean_error(D);
  const double DE = std::sqrt(std::numbers::pi * 1.0) / (4.0 * nu * engine::henderson_g(nu));
  EXPECT_NEAR(DE, structure::self_diffusion_first_order(s.model, nu, engine::henderson_g(nu), 1.0),
              1e-12 * DE);
  std::printf("nu = %.2f: D = %.4f +- %.4f, D_E = %.4f, D/D_E = %.4f +- %.4f\n", nu, d.mean,
              d.error, DE, d.mean / DE, d.error / DE);
  EXPECT_GT(d.mean / DE, 0.97);
  EXPECT_LT(d.mean / DE, 1.15);
}

}  // namespace
}  // namespace roughgas
