// theory_for against the laws and against simulations of the drives the engine has.
#include <gtest/gtest.h>

#include <cmath>

#include "analysis/summarize.hpp"
#include "ensemble/ensemble.hpp"
#include "scene/parser.hpp"

namespace {

using namespace roughgas;

Scene translational_scene(double r) {
  return parse_scene_string(R"(
[system]
N = 1024
area_fraction = 0.34
[collision]
r = )" + std::to_string(r) + R"(
r_t = 1.0
[driving.translational]
f_dr = 50.0
T_dr = 0.2
[run]
replicas = 4
equilibrate = 100
sample = 300
[observe]
histograms = []
snapshot = false
)");
}

TEST(TheoryFor, EveryDriveHasItsTheory) {
  auto scene = translational_scene(0.5);
  auto t = analysis::theory_for(scene);
  EXPECT_TRUE(t.driven);
  ASSERT_TRUE(t.prediction.steady.exists) << t.prediction.steady.reason;
  EXPECT_NEAR(t.prediction.steady.R, 1.0, 1e-12);  // R = B/C = 1 at r_t = 1
  scene.model.rotational = engine::Driving{10.0, 10.0};
  t = analysis::theory_for(scene);
  ASSERT_TRUE(t.prediction.steady.exists);
  EXPECT_GT(t.prediction.steady.R, 1.0);  // spin driving on top raises T_rot
  scene.model.translational.reset();
  scene.model.rotational.reset();
  t = analysis::theory_for(scene);
  EXPECT_FALSE(t.driven);
  EXPECT_FALSE(t.prediction.steady.exists);
  EXPECT_TRUE(t.prediction.cooling.exists);
}

// Near r = 1 mean field is accurate: a translationally driven gas at r = 0.97 lies within a
// few per cent of it, and the energy balance is exact (injection H_tr (N-1)/N per particle).
TEST(TheoryFor, TranslationalDrivingMatchesSimulationNearElastic) {
  const Scene scene = translational_scene(0.97);
  EnsembleOptions o;
  o.last = scene.run.replicas;
  o.threads = 2;
  const auto run = run_ensemble(scene, o);
  analysis::AnalysisOptions ao;
  ao.bootstrap_resamples = 0;
  ao.toys = 0;
  const auto s = analysis::summarize(scene, run.results, ao);
  const auto& th = s.theory.prediction.steady;
  ASSERT_TRUE(th.exists);
  EXPECT_NEAR(s.find("T_tr")->value / th.T_tr, 1.0, 0.03);
  EXPECT_NEAR(s.find("R")->value, th.R, 0.02);
  EXPECT_NEAR(s.find("collision_rate")->value / th.collision_rate, 1.0, 0.03);
  const double H_tr = 50.0 * 0.2 * (1024 - 1.0) / 1024;
  const auto* inj = s.find("injection_rate");
  EXPECT_NEAR(inj->value, H_tr, 4.0 * *inj->error);
  const auto* diss = s.find("dissipation_rate");
  EXPECT_NEAR(diss->value, H_tr, 4.0 * std::hypot(*diss->error, *inj->error));
}

}  // namespace
