#pragma once
// The one runner: a scene or a sweep into a folder, with every output written there. run,
// sweep, merge, paper and cost all go through it.
#include <atomic>
#include <chrono>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "analysis/summarize.hpp"
#include "app/cli.hpp"
#include "app/output_dir.hpp"
#include "ensemble/replica.hpp"
#include "scene/scene.hpp"

namespace roughgas::app {

struct RunOptions {
  std::string resume_from;  // a checkpoint to continue from
  // Null: AnalysisOptions' defaults. Given: its toys, and summary.json records the analysis
  // under "analysis". Either way the resamples are the scene's observe.bootstrap (so scene.toml
  // and summary.json say what was done) and the threads thread_count(cl).
  const analysis::AnalysisOptions* analysis = nullptr;
  bool progress = true;    // per-replica progress on stderr (never with cl.quiet)
  bool checkpoint = true;  // DIR/checkpoint.bin on interrupt and every cl.checkpoint_every s
  // Given: write_outputs writes this summary instead of summarising again (its cost is
  // replaced by write_outputs' argument plus the seconds spent since).
  const analysis::Summary* summarized = nullptr;
  // false: the run's report without figures and report.html (the points of paper and cost,
  // whose own reports draw them; `roughgas report DIR` adds them).
  bool figures = true;
  // The stop flag the ensemble and the analysis poll. Null: the one SIGINT and SIGTERM set
  // (install_signal_handlers). The Python module passes its own (Ctrl-C in the interpreter).
  const std::atomic<bool>* interrupt = nullptr;
  // Given: the finished replicas' results are moved here (the Python module's CSV texts).
  std::vector<ReplicaResult>* results_out = nullptr;
};

// A signal arrived after the simulation, during the analysis or the report (exit 4).
struct Interrupted : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct RunOutcome {
  analysis::Summary summary;
  bool interrupted = false;      // a checkpoint (or nothing) was written instead of results
  std::string checkpoint_error;  // interrupted, but the checkpoint could not be written
};

// The scene named on the command line with its --set/--replicas/--seed overrides and `extra`
// overrides applied after them; initial temperatures resolved. Throws InputError.
Scene load_scene(const CommandLine& cl, std::vector<std::string> extra = {});
// Under mpirun every rank computes; only rank 0 writes files and prints.
bool writer_rank();
// Without [initial], start where the replica should end up, so little of the run is transient:
// the mean-field steady state when driven, the homogeneous cooling ratio when cooling.
void resolve_initial_state(Scene& scene);
int thread_count(const CommandLine& cl);
// Creates DIR and proves it is writable (InputError otherwise). The top folder of a command
// is claimed (locked and checked) with claim_output_folder (app/output_dir.hpp) instead.
void prepare_output_dir(const std::string& dir);
// The command that continues an interrupted `run` into dir: the program as invoked, the scene,
// every --set, --replicas, --seed, --threads, --checkpoint-every, --quiet, shell-quoted.
std::string resume_command(const CommandLine& cl, const std::string& dir);

// Runs replicas [first, last) of scene into dir (which must exist) and writes every result file
// there; an empty dir writes nothing (the summary and results_out hold the numbers). Interrupted
// (SIGINT/SIGTERM): returns with interrupted set and no result files. With run.target (whole
// ensemble, no resume, not under MPI) the ensemble grows in batches from run.replicas until every
// target is met or run.max_replicas; summary.target says how. A shard writes scene.toml,
// replicas.bin and a short summary.json (no bootstrap, no report).
RunOutcome run_into(const Scene& scene, const std::string& dir, int first, int last,
                    const CommandLine& cl, const RunOptions& opts = {});

// The summary and every result file of finished replicas `results` of scene, into dir:
// scene.toml and replicas.bin first, then the CSVs, the report, and summary.json last.
analysis::Summary write_outputs(const Scene& scene, const std::string& dir,
                                std::span<const ReplicaResult> results, const analysis::Cost& cost,
                                const CommandLine& cl, const RunOptions& opts = {});

// summarize() of replicas `results` of scene with the command line's threads, the scene's
// bootstrap and the progress line; a shard (replicas A:B of a larger ensemble) gets no
// bootstrap and no toys (merge makes them). Throws Interrupted on a signal.
analysis::Summary summarize_run(const Scene& scene, std::span<const ReplicaResult> results,
                                const CommandLine& cl, const RunOptions& opts,
                                const std::string& dir);

// The CSVs, the report and summary.json (last) of a summarized run; returns the summary as
// written, with the report's seconds in cost.report_s and added to cost.wall_s (manifest.json
// quotes that total). A failure (a full disk) says what is kept: replicas.bin and scene.toml,
// from which `roughgas report DIR` finishes.
// A signal (or *interrupt, when given) during the report throws Interrupted before
// summary.json is written.
analysis::Summary write_run_files(const std::string& dir, const analysis::Summary& summary,
                                  std::span<const ReplicaResult> results, bool figures = true,
                                  const std::atomic<bool>* interrupt = nullptr);

// One axis of a sweep: keys varied together, one tuple of values per point.
struct SweepAxis {
  std::vector<std::string> keys;
  std::vector<std::vector<std::string>> values;
};
struct SweepPlan {
  std::vector<SweepAxis> axes;     // a grid, first axis slowest
  std::vector<std::string> base;   // overrides before each point's own
  bool command_line_wins = false;  // --set applied after the point's values (paper's plans)
  std::string label;               // progress label prefix
  // Given: the sweep's folder is claimed (locked and checked, app/output_dir.hpp) for the
  // sweep; absent: it is only created (a part of `paper`, whose folder paper claims).
  std::optional<ClaimOptions> claim;
};
// Wall seconds since t0 (the phases of `cost`).
double seconds_since(std::chrono::steady_clock::time_point t0);
// The points of a sweep plan: each a list of KEY=VALUE overrides (grid, first axis slowest).
std::vector<std::vector<std::string>> sweep_points(const SweepPlan& plan);
// A point's KEY=VALUE overrides as (key, value) pairs, in order (as sweep.json's "point").
std::vector<std::pair<std::string, std::string>> point_assignments(
    const std::vector<std::string>& point);
// The axes of --vary (sweep and theory): a key may be a comma-separated tuple varied together
// ("a,b=1:2,3:4" zips a and b). Throws InputError.
SweepPlan sweep_plan_of(const CommandLine& cl);
// Validates every point, then runs each into its folder (point_directories) and writes sweep.json,
// sweep.csv and the report. Returns nothing when interrupted (finished points stay).
std::optional<analysis::Sweep> run_sweep_into(const CommandLine& cl, const SweepPlan& plan,
                                              const std::string& dir, const RunOptions& opts = {});

// Prints the headline numbers and where the results are.
void print_summary_line(const analysis::Summary& summary, const std::string& dir);

// Set by SIGINT/SIGTERM; a running ensemble checkpoints and stops.
void install_signal_handlers();

}  // namespace roughgas::app
