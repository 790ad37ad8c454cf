// The initial state of a scene without [initial]: the mean-field state of theory/ it should
// end up in, computed here from theory/ directly.
#include <gtest/gtest.h>

#include <string>

#include "analysis/initial_state.hpp"
#include "scene/parser.hpp"
#include "theory/mean_field.hpp"

namespace {

using namespace roughgas;

Scene scene_of(const std::string& extra) {
  return parse_scene_string(R"(
[system]
N = 256
area_fraction = 0.34
[collision]
r = 0.5
r_t = 0.4
[run]
replicas = 2
equilibrate = 10
sample = 10
)" + extra);
}

TEST(InitialState, SpinDrivenSceneStartsAtTheMeanFieldSteadyState) {
  Scene s = scene_of("[driving.rotational]\nf_dr = 10.0\nT_dr = 3.0\n");
  analysis::resolve_initial_state(s);
  const auto c = theory::coefficients(0.34, s.model.q, 0.5, 0.4);
  const auto steady = theory::steady_state(c, 10.0 * 3.0);
  ASSERT_TRUE(steady.exists);
  EXPECT_DOUBLE_EQ(s.model.T_tr0, steady.T_tr);
  EXPECT_DOUBLE_EQ(s.model.T_rot0, steady.T_rot);
  // R = A/B of the coefficients: the state is the balance, not a guess.
  EXPECT_NEAR(s.model.T_rot0 / s.model.T_tr0, c.A / c.B, 1e-12);
}

TEST(InitialState, CoolingSceneStartsAtTheHomogeneousCoolingRatio) {
  Scene s = scene_of("");
  analysis::resolve_initial_state(s);
  const auto cooling = theory::cooling(theory::coefficients(0.34, s.model.q, 0.5, 0.4));
  ASSERT_TRUE(cooling.exists && cooling.R);
  EXPECT_EQ(s.model.T_tr0, 1.0);
  EXPECT_DOUBLE_EQ(s.model.T_rot0, *cooling.R);
}

TEST(InitialState, AGivenInitialStateIsKept) {
  Scene s = scene_of(
      "[driving.rotational]\nf_dr = 10.0\nT_dr = 3.0\n[initial]\nT_tr = 2.5\n"
      "T_rot = 0.5\n");
  analysis::resolve_initial_state(s);
  EXPECT_EQ(s.model.T_tr0, 2.5);
  EXPECT_EQ(s.model.T_rot0, 0.5);
}

TEST(InitialState, DecoupledRotationKeepsUnitSpinTemperature) {
  // r_t = -1 under translational driving: T_rot decouples (theory reports 0), so the spins
  // start at T_rot = 1 and T_tr at the Haff balance (H_tr/(G A))^(2/3).
  Scene s = parse_scene_string(R"(
[system]
N = 256
area_fraction = 0.34
[collision]
r = 0.5
r_t = -1.0
[driving.translational]
f_dr = 10.0
T_dr = 1.0
[run]
replicas = 2
equilibrate = 10
sample = 10
)");
  analysis::resolve_initial_state(s);
  const auto c = theory::coefficients(0.34, s.model.q, 0.5, -1.0);
  const double H_tr = 10.0 * 1.0 * (256 - 1.0) / 256;
  EXPECT_NEAR(s.model.T_tr0, std::pow(H_tr / (c.G * c.A), 2.0 / 3.0), 1e-12);
  EXPECT_EQ(s.model.T_rot0, 1.0);
}

}  // namespace
