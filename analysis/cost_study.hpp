#pragma once
// cost.json, typed: the budgets of a `roughgas cost` study, how each error scales with CPU time
// over them, and the systematic knobs. reports/summary_json.cpp spells its keys (the same field
// tables as summary.json).
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "analysis/summary.hpp"

namespace roughgas::analysis {

// One budget: replicas × sampled span, and what its run measured.
struct CostLevel {
  int level = 0, replicas = 0;
  double sample = 0;             // collisions per particle sampled
  double cpu_s = 0, wall_s = 0;  // = cost.cpu_s, cost.wall_s
  std::string cpu_s_text, wall_s_text;
  std::uint64_t collisions = 0, seed = 0;
  std::string version;
  Cost cost;
  std::map<std::string, Observable> observables;  // the priced ones the scene measures
};

// error ∝ cpu_s^exponent: a log-log least-squares line over the levels.
struct CostScaling {
  double exponent = 0, log_prefactor = 0;
  int points = 0;
  std::optional<double> exponent_error;  // absent with two points
  std::string exponent_text, first_error_text, last_error_text;
  // --target KEY=ERROR: the CPU seconds for that error, from error ∝ cost^−1/2.
  std::optional<double> target, target_cpu_s;
  std::optional<std::string> target_text;
};

// One setting changed against the middle budget, and the shift of each estimate ("Δ(σ)" text).
struct CostKnob {
  std::string knob, setting;
  double cpu_s = 0;
  std::string cost_text;
  std::map<std::string, std::string> changes;
};

struct CostStudy {
  std::string version, scene;  // scene: the scene file's path
  std::string analysis, description, knob_note, advice;
  std::vector<CostLevel> levels;
  std::map<std::string, CostScaling> scaling;
  std::vector<CostKnob> knobs;
};

}  // namespace roughgas::analysis
