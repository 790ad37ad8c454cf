#pragma once
// `roughgas paper`: Figs. 1-4 of the paper plus the driving-frequency check, one report.
// Also the runners `paper` and `cost` share: one ensemble, or a one-axis sweep, with explicit
// analysis options (bootstrap resamples, toys), files written as `run` / `sweep` write them.
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "analysis/summarize.hpp"
#include "app/cli.hpp"
#include "scene/scene.hpp"

namespace roughgas::app {

// Runs all replicas of scene into dir (created) and writes summary.json, CSVs, replicas.bin and
// the report there, like `run`. Returns the summary. Throws on interruption.
nlohmann::json run_point_into(const Scene& scene, const std::string& dir, const CommandLine& cl,
                              const AnalysisOptions& ao);

// One axis (keys varied together, a tuple of values per point) over the scene cl.scene with
// `base` overrides; writes dir/point-k/..., dir/sweep.json, dir/sweep.csv and the report, in the
// format of `roughgas sweep`. Returns sweep.json's content.
nlohmann::json run_sweep_into(const CommandLine& cl, const std::vector<std::string>& base,
                              const std::vector<std::string>& keys,
                              const std::vector<std::vector<std::string>>& values,
                              const std::string& dir, const AnalysisOptions& ao);

// The plan: --quick (N = 1024), full (N = 11025) or, with the environment variable
// ROUGHGAS_PAPER_PLAN=tiny, a seconds-long plan for the tests. cl.sets (if given) apply to
// every part after the plan's own settings.
int paper_command(const CommandLine& cl);

}  // namespace roughgas::app
