#pragma once
// `roughgas cost SCENE [--target KEY=ERROR]...`: accuracy against time. Runs the scene at
// five budgets (replicas and sampled span doubling alternately, the largest being the scene's
// own), fits error ∝ cost^b for T_rot, R, α_ω and α_v, predicts the CPU time a target error
// needs, and prices the systematic knobs (N, t_c, equilibration, bins, histogram range, fit
// method and range) as "change of the estimate and its cost". Writes DIR/cost.json, cost.csv,
// a figure and report.md.
#include "app/cli.hpp"

namespace roughgas::app {

int cost_command(const CommandLine& cl);

}  // namespace roughgas::app
