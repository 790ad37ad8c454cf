#pragma once
// `roughgas cost SCENE [--target KEY=ERROR]...`: accuracy against time. Runs the scene at
// five distinct budgets (replicas and sampled span doubling alternately, the largest being the
// scene's own; cost_budgets), fits error ∝ cost^b for T_rot, R, α_ω and α_v, predicts the CPU time
// a target error needs, and prices the systematic knobs (N, t_c, equilibration, bins, histogram
// range, fit method and range) as "change of the estimate and its cost". Writes DIR/cost.json,
// cost.csv, a figure and report.md.
#include <utility>
#include <vector>

#include "app/cli.hpp"

namespace roughgas::app {

// The five budgets (replicas, collisions per particle sampled) of a scene with `replicas` and
// `sample`, smallest first, the last being the scene's own. Going down, the sampled span and the
// replicas halve alternately; where the replicas cannot halve (at least 2 are needed for a
// standard error) the span halves instead, so no budget repeats.
std::vector<std::pair<int, double>> cost_budgets(int replicas, double sample);

int cost_command(const CommandLine& cl);

}  // namespace roughgas::app
