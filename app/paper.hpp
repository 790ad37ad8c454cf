#pragma once
// `roughgas paper`: Figs. 1-4 of the paper plus the driving-frequency check, one report.
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "analysis/summarize.hpp"
#include "app/cli.hpp"
#include "app/runner.hpp"
#include "scene/scene.hpp"

namespace roughgas::app {

// Runs all replicas of req.scene into req.dir (created) as `run` does, without progress,
// checkpoints or figures (a part of paper or cost: req.analysis is the study's). Returns the
// summary. Throws on interruption.
analysis::Summary run_point_into(RunRequest req);

// The plan: --quick (N = 1024), full (N = 11025) or, with the environment variable
// ROUGHGAS_PAPER_PLAN=tiny, a seconds-long plan for the tests. cl.sets (if given) apply to
// every part after the plan's own settings.
int paper_command(const CommandLine& cl);

}  // namespace roughgas::app
