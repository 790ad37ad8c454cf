#pragma once
// The command line -> the runner's typed requests (app/runner.hpp). Only the CLI layer knows
// CommandLine; the runner and the Python module see SceneSource, RunRequest, SweepRequest.
#include <string>
#include <vector>

#include "app/cli.hpp"
#include "app/runner.hpp"

namespace roughgas::app {

// The scene named on the command line with its --set, --replicas N and --seed.
SceneSource scene_source(const CommandLine& cl);
// load_scene(scene_source(cl), extra).
Scene load_scene(const CommandLine& cl, const std::vector<std::string>& extra = {});
// A request for `scene` with the command line's --threads, --quiet, --checkpoint-every (the
// folder and replica range are the caller's).
RunRequest run_request(const CommandLine& cl, Scene scene);
// A sweep of the command line's --vary over its scene into dir, each point as run_request.
SweepRequest sweep_request(const CommandLine& cl, SweepPlan plan, const std::string& dir);
// sweep_plan(cl.vary).
SweepPlan sweep_plan_of(const CommandLine& cl);
// The command that continues an interrupted `run` into dir: the program as invoked, the scene,
// every --set, --replicas, --seed, --threads, --checkpoint-every, --quiet, shell-quoted.
std::string resume_command(const CommandLine& cl, const std::string& dir);
// The `roughgas run` command that recreates the scene exactly (same fingerprint, name and
// source; overrides in load_scene's order), then `extra` overrides: the note listing what a
// stopped MPI run misses.
std::string rerun_command(const CommandLine& cl, const std::vector<std::string>& extra);

}  // namespace roughgas::app
