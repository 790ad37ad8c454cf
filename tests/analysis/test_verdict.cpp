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

}  // namespace
