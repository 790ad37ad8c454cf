#pragma once
// `roughgas paper`: Figs. 1-4 of the paper plus the driving-frequency check, one report.
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "analysis/summarize.hpp"
#include "app/cli.hpp"
#include "scene/scene.hpp"

namespace roughgas::app {

// Runs all replicas of scene into dir (created) with explicit analysis options, as `run` does,
// without progress or checkpoints. Returns the summary. Throws on interruption.
analysis::Summary run_point_into(const Scene& scene, const std::string& dir, const CommandLine& cl,
                                 const analysis::AnalysisOptions& ao);

// The plan: --quick (N = 1024), full (N = 11025) or, with the environment variable
// ROUGHGAS_PAPER_PLAN=tiny, a seconds-long plan for the tests. cl.sets (if given) apply to
// every part after the plan's own settings.
int paper_command(const CommandLine& cl);

}  // namespace roughgas::app
