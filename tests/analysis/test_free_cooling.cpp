// Free cooling against Haff's homogeneous cooling state (HCS), and the verdict on whether the
// gas stays in it.
#include <gtest/gtest.h>

#include <cmath>

#include "analysis/initial_state.hpp"
#include "analysis/summarize.hpp"
#include "ensemble/ensemble.hpp"
#include "scene/parser.hpp"

namespace {

using namespace roughgas;

Scene cooling_gas(int N, double nu, int replicas, double sample, bool hcs_start = true,
                  const std::string& extra = "") {
  auto s = parse_scene_string(R"(
[system]
N = 256
area_fraction = 0.05
q = 0.4
[collision]
r = 0.9
r_t = 0.0
[run]
seed = 4
replicas = 8
equilibrate = 5
sample = 30
samples = 60
[observe]
histograms = []
snapshot = false
)" + extra);
  s.model.N = N;
  s.model.area_fraction = nu;
  s.run.replicas = replicas;
  s.run.sample = sample;
  // T_tr = 1, T_rot = R_HCS, as `roughgas run` starts it (else T_tr = T_rot = 1).
  if (hcs_start) analysis::resolve_initial_state(s);
  return s;
}

struct Run {
  std::vector<ReplicaResult> results;
  analysis::Summary summary;
};

Run run(const Scene& scene) {
  EnsembleOptions o;
  o.last = scene.run.replicas;
  o.threads = 2;
  auto r = run_ensemble(scene, o);
  analysis::AnalysisOptions a;
  a.bootstrap_resamples = 0;
  a.toys = 0;
  auto s = analysis::summarize(scene, r.results, a);
  return {std::move(r.results), std::move(s)};
}

// N = 256, nu = 0.05, r = 0.9, r_t = 0: the gas stays in the HCS over this span (measured:
// R and the Haff slope flat by quarter over 64 replicas). Laws: the rate falls as Haff says, yet
// run.sample collisions per particle are sampled (within 5 %; equal time intervals from the first
// rate gave 12 of 30); R stays constant ("homogeneous"). R lies a few percent below the mean
// field's R_HCS, a documented deviation of the Maxwellian theory (docs/physics.md, Free cooling:
// -3.8(4) % measured at r_t = 0 over 128 replicas).
TEST(FreeCooling,
     HomogeneousCoolingStateSamplesTheAskedCollisionsAndRLiesAFewPercentBelowMeanField) {
  const auto scene = cooling_gas(256, 0.05, 16, 30);
  const auto r = run(scene);
  for (const auto& x : r.results) {
    const double per_particle = 2.0 * static_cast<double>(x.collisions) / scene.model.N;
    EXPECT_NEAR(per_particle, 30.0, 1.5) << "replica " << x.index;
  }
  const auto& s = r.summary;
  ASSERT_TRUE(s.homogeneity.has_value());
  EXPECT_EQ(s.homogeneity->verdict, "homogeneous") << s.homogeneity->detail;
  ASSERT_TRUE(s.theory.prediction.cooling.R.has_value());
  const double R_mf = *s.theory.prediction.cooling.R;
  const auto* R = s.find("R");
  ASSERT_TRUE(R && R->error);
  const double dev = R->value / R_mf - 1.0, err = *R->error / R_mf;
  EXPECT_NEAR(dev, -0.038, 3.0 * std::hypot(err, 0.004)) << "R = " << R->text << ", R_HCS " << R_mf;
  EXPECT_LT(dev, 0.0) << "R = " << R->text << ", R_HCS " << R_mf;
}

// N = 1024, nu = 0.1, same disks: in this larger, denser box the gas leaves the HCS within the
// span (R falls from 0.34 in the first quarter to a tenth of that, the
// cooling slows). The verdict must flag it, with when it happened.
TEST(FreeCooling, GasThatLeavesTheHomogeneousCoolingStateIsFlaggedWithTheTimeItLeft) {
  const auto scene = cooling_gas(1024, 0.1, 8, 100, true, "structure = true\n");
  const auto r = run(scene);
  const auto& s = r.summary;
  ASSERT_TRUE(s.homogeneity.has_value());
  EXPECT_EQ(s.homogeneity->verdict, "inhomogeneous") << s.homogeneity->detail;
  ASSERT_TRUE(s.homogeneity->since_t && s.homogeneity->since_collisions_per_particle);
  EXPECT_GT(*s.homogeneity->since_t, 0.0);
  EXPECT_GT(*s.homogeneity->since_collisions_per_particle, 0.0);
  EXPECT_LT(*s.homogeneity->since_collisions_per_particle, 100.0);
  ASSERT_EQ(s.homogeneity->quarters.size(), 4u);
  ASSERT_TRUE(s.homogeneity->quarters.front().R && s.homogeneity->quarters.back().R);
  EXPECT_LT(s.homogeneity->quarters.back().R->value,
            0.9 * s.homogeneity->quarters.front().R->value);
  // The density fluctuations on the box scale grow as it clusters.
  ASSERT_TRUE(s.homogeneity->quarters.front().S_k_min && s.homogeneity->quarters.back().S_k_min);
  EXPECT_GT(s.homogeneity->quarters.back().S_k_min->value,
            s.homogeneity->quarters.front().S_k_min->value)
      << s.homogeneity->detail;
}

// The stable gas started at R = 1, 2.6 times R_HCS, with 5 collisions per particle discarded:
// R relaxes during the first quarter and then stays. That is a transient toward the HCS, not
// a departure from it, and must not be called "inhomogeneous".
TEST(FreeCooling, TransientTowardTheHomogeneousCoolingStateIsNoDepartureFromIt) {
  const auto r = run(cooling_gas(256, 0.05, 16, 30, false));
  ASSERT_TRUE(r.summary.homogeneity.has_value());
  EXPECT_NE(r.summary.homogeneity->verdict, "inhomogeneous") << r.summary.homogeneity->detail;
}

}  // namespace
