#pragma once
// paper.json, typed: what `roughgas paper` ran (the plan's mode, its parts' folders, the wall
// time and the full-run estimate). reports/summary_json.cpp spells its keys (the same field
// tables as summary.json).
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace roughgas::analysis {

// A point of the paper's plan that has no steady state and is not run.
struct PaperNotSimulated {
  int r_t = 0;  // an integer in the file (-1)
  std::string reason;
};

struct PaperRecord {
  std::string version, mode, description, analysis, caveats;
  std::map<std::string, std::string> parts;  // e.g. "fig2" -> its folder, relative
  // A plan with target errors: the targets as given, the first batch and the cap of replicas.
  std::optional<std::string> targets;
  std::optional<int> first_batch, max_replicas;
  std::optional<std::string> fig2_note;
  std::vector<PaperNotSimulated> not_simulated;  // absent when empty
  double wall_s = 0, planned_collisions = 0;
  // Quick and tiny plans: the full plan's wall time at this run's pace, in s and in words.
  std::optional<double> full_run_estimate_s;
  std::optional<std::string> full_run_estimate;
};

}  // namespace roughgas::analysis
