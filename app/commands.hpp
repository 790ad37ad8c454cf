#pragma once
// The subcommands of `roughgas`. Each returns the process exit code; bad input throws
// InputError (exit 2, nothing written), failures inside a run return 3.
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "analysis/summarize.hpp"
#include "app/cli.hpp"
#include "ensemble/replica.hpp"
#include "scene/scene.hpp"

namespace roughgas::app {

inline constexpr int kExitOk = 0;
inline constexpr int kExitInput = 2;
inline constexpr int kExitFailure = 3;
inline constexpr int kExitInterrupted = 4;  // a checkpoint was written; --resume continues

int run_command(const CommandLine& cl);
int sweep_command(const CommandLine& cl);
int theory_command(const CommandLine& cl);
int merge_command(const CommandLine& cl);
int report_command(const CommandLine& cl);

// Building blocks shared by the subcommands (run, sweep, cost, paper).
// The scene named on the command line with its --set/--replicas/--seed overrides and `extra`
// overrides applied after them; initial temperatures resolved. Throws InputError.
Scene load_scene(const CommandLine& cl, std::vector<std::string> extra = {});
int thread_count(const CommandLine& cl);
// Creates DIR and proves it is writable (InputError otherwise).
void prepare_output_dir(const std::string& dir);

struct EnsembleOutcome {
  nlohmann::json summary;
  std::vector<ReplicaResult> results;
  bool interrupted = false;
};
// How run_scene_into runs and analyses a scene; the defaults are what `roughgas run` does.
struct SceneRunOptions {
  std::string resume_from;  // a checkpoint to continue from
  // Null: AnalysisOptions' defaults. Given: its toys, and summary.json records the analysis
  // under "analysis". Either way the resamples are the scene's observe.bootstrap (so scene.toml
  // and summary.json say what was done) and the threads thread_count(cl).
  const AnalysisOptions* analysis = nullptr;
  bool progress = true;    // per-replica progress on stderr (never with cl.quiet)
  bool checkpoint = true;  // DIR/checkpoint.bin on interrupt and every cl.checkpoint_every s
};
// Runs replicas [first, last) of scene into dir (which must exist) and writes every result file
// there (scene.toml, summary.json, CSVs, replicas.bin, report). Interrupted (SIGINT/SIGTERM):
// returns with interrupted set and no result files.
EnsembleOutcome run_scene_into(const Scene& scene, const std::string& dir, int first, int last,
                               const CommandLine& cl, const SceneRunOptions& opts = {});
// Prints the headline numbers and where the results are.
void print_summary_line(const nlohmann::json& summary, const std::string& dir);

// Set by SIGINT/SIGTERM; a running ensemble checkpoints and stops.
void install_signal_handlers();

}  // namespace roughgas::app
