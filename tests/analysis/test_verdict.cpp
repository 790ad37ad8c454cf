// The steady-state verdict on simulations: a transient that the data show must not pass as
// "reached", however few replicas there are.
#include <gtest/gtest.h>

#include "analysis/summarize.hpp"
#include "ensemble/ensemble.hpp"
#include "scene/parser.hpp"

namespace {

using namespace roughgas;

// The demo gas (steady state T_tr ~ 17, T_rot ~ 62 in units of T_dr), 100 collisions per
// particle sampled: a start at T = 0.5 relaxes within the first ~10 % of that span (at N = 256
// and a 3x longer span the transient is within the noise of one replica's halves).
Scene demo_gas(const std::string& extra) {
  return parse_scene_string(R"(
[system]
N = 1024
area_fraction = 0.34
q = 0.4
[collision]
r = 0.1
r_t = 1.0
[driving.rotational]
f_dr = 100.0
T_dr = 1.0
[run]
seed = 3
replicas = 2
sample = 100
samples = 100
[observe]
histograms = []
snapshot = false
)" + extra);
}

analysis::Summary run(const Scene& scene) {
  EnsembleOptions o;
  o.last = scene.run.replicas;
  o.threads = 2;
  const auto r = run_ensemble(scene, o);
  analysis::AnalysisOptions a;
  a.bootstrap_resamples = 0;
  a.toys = 0;
  return analysis::summarize(scene, r.results, a);
}

// Two replicas started at T_tr = T_rot = 0.5 with no equilibration. With 2 replicas
// the pooled drift test has a 235-sigma threshold and could not fail; the per-replica tests
// must see the relaxation from 0.5 to ~17.
TEST(SteadyStateVerdict, TwoReplicasStartedFarFromTheSteadyStateAreNotReached) {
  auto scene = demo_gas(R"(
[initial]
T_tr = 0.5
T_rot = 0.5
)"
                        "\n");
  scene.run.equilibrate = 0;
  const auto s = run(scene);
  EXPECT_FALSE(s.steady_state.reached()) << s.steady_state.detail;
  EXPECT_EQ(s.steady_state.verdict, stats::Verdict::not_reached) << s.steady_state.detail;
}

// The same two replicas started at the mean-field steady state and equilibrated: no test
// fails (the verdict may be reached, or inconclusive when a series is short).
TEST(SteadyStateVerdict, TwoEquilibratedReplicasDoNotFail) {
  auto scene = demo_gas("");
  scene.run.equilibrate = 200;
  const auto s = run(scene);
  EXPECT_NE(s.steady_state.verdict, stats::Verdict::not_reached) << s.steady_state.detail;
}

// A periodically driven steady state sampled several times per kick period: T_rot jumps at
// each kick and decays until the next, so the series is a sawtooth. A least-squares slope
// through whole periods of a sawtooth is not zero (here about -16 % of T_rot over the span
// when fitted to the raw series, 7 sigma), and the replicas, kicked at the same instants, all
// lean alike. Law: a stationary periodically driven gas is a steady state; the verdict must say
// "reached" (it tests means over whole kick periods).
Scene sawtooth_gas(double f_dr) {
  return parse_scene_string(R"(
[system]
N = 256
area_fraction = 0.34
q = 0.4
[collision]
r = 0.5
r_t = 1.0
[driving.rotational]
f_dr = )" + std::to_string(f_dr) +
                            R"(
T_dr = )" + std::to_string(100.0 / f_dr) +
                            R"(
[run]
seed = 5
replicas = 8
equilibrate = 100
sample = 300
samples = 120
[observe]
histograms = []
snapshot = false
)");
}

TEST(SteadyStateVerdict,
     PeriodicallyDrivenSteadyStateAtAKickRateOfOneTwentiethOfTheCollisionRateIsReached) {
  const auto scene = sawtooth_gas(0.32);  // H_dr = 100: Omega = 6.35 measured
  const auto s = run(scene);
  const double omega = s.find("collision_rate")->value;
  ASSERT_NEAR(0.32 / omega, 0.05, 0.01) << "the scene no longer kicks at 0.05 Omega";
  EXPECT_EQ(s.steady_state.verdict, stats::Verdict::reached) << s.steady_state.detail;
  EXPECT_NE(s.steady_state.detail.find("whole kick periods"), std::string::npos)
      << s.steady_state.detail;
}

// The same gas started at T = 0.5 with no equilibration relaxes toward T_tr ~ 18 over the
// sampled span: the period means drift, and the verdict must say so.
TEST(SteadyStateVerdict, PeriodicallyDrivenGasStillRelaxingIsNotReached) {
  auto scene = sawtooth_gas(0.32);
  scene.run.equilibrate = 0;
  scene.model.T_tr0 = 0.5;
  scene.model.T_rot0 = 0.5;
  scene.initial_given = true;
  const auto s = run(scene);
  EXPECT_EQ(s.steady_state.verdict, stats::Verdict::not_reached) << s.steady_state.detail;
}

// Rough elastic disks (r = 1, r_t = 1) conserve energy: started at T_tr = 1, T_rot = 2.5
// they share it equally over three degrees of freedom, T_tr = T_rot = (2 + 2.5)/3 = 1.5, with
// Maxwellian velocities and spins (kurtosis 3). Law: such a gas, equilibrated, is an
// equilibrium; the verdict says "equilibrium: no drift" and the theory is that equilibrium.
Scene elastic_gas() {
  return parse_scene_string(R"(
[system]
N = 256
area_fraction = 0.2
q = 0.4
[collision]
r = 1.0
r_t = 1.0
[initial]
T_tr = 1.0
T_rot = 2.5
[run]
seed = 9
replicas = 8
equilibrate = 50
sample = 200
samples = 100
[observe]
histograms = []
snapshot = false
)");
}

TEST(SteadyStateVerdict, ElasticGasIsAnEquilibriumWithTheMaxwellianAsItsTheory) {
  const auto s = run(elastic_gas());
  EXPECT_EQ(s.steady_state.verdict, stats::Verdict::equilibrium) << s.steady_state.detail;
  EXPECT_TRUE(s.steady_state.reached());
  EXPECT_STREQ(s.steady_state.text(), "equilibrium: no drift");
  ASSERT_TRUE(s.theory.equilibrium.has_value());
  const auto& e = *s.theory.equilibrium;
  EXPECT_DOUBLE_EQ(e.T_tr, 1.5);
  EXPECT_DOUBLE_EQ(e.T_rot, 1.5);
  EXPECT_EQ(e.K, 3.0);
  EXPECT_EQ(e.a2, 0.0);
  // Equipartition, measured: within 3 standard errors of the equilibrium temperatures.
  for (const char* k : {"T_tr", "T_rot"}) {
    const auto* o = s.find(k);
    ASSERT_TRUE(o && o->error) << k;
    EXPECT_NEAR(o->value, 1.5, 3.0 * *o->error) << k << " = " << o->text;
  }
}

// The same gas with no equilibration: T_tr rises from 1 toward 1.5 during the sampled span,
// and an elastic gas that drifts is no equilibrium.
TEST(SteadyStateVerdict, ElasticGasStillSharingItsEnergyIsNotReached) {
  auto scene = elastic_gas();
  scene.run.equilibrate = 0;
  scene.run.sample = 20;
  const auto s = run(scene);
  EXPECT_EQ(s.steady_state.verdict, stats::Verdict::not_reached) << s.steady_state.detail;
}

}  // namespace
