#pragma once
// The one runner: a scene or a sweep into a folder, with every output written there. run,
// sweep, merge, paper and cost all go through it.
#include <atomic>
#include <chrono>
#include <cstdint>
#include <functional>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "analysis/summarize.hpp"
#include "app/output_dir.hpp"
#include "ensemble/replica.hpp"
#include "scene/scene.hpp"

namespace roughgas::app {

// Where a scene comes from and the overrides on it, applied in this order: `sets`, then
// run.replicas = replicas and run.seed = seed. The CLI and the Python module both load scenes
// through load_scene(SceneSource).
struct SceneSource {
  std::string path;               // a scene file; empty: `toml`
  std::string toml;               // TOML text (a dict the Python package turned into TOML)
  std::string name = "scene";     // the scene's name when it comes as text
  std::vector<std::string> sets;  // "KEY=VALUE" overrides, in order
  std::optional<int> replicas;
  std::optional<std::uint64_t> seed;
  // The file, or "<name>" for text (sweep.json's scene, the theory table's).
  std::string label() const { return path.empty() ? "<" + name + ">" : path; }
};

// The scene with every override of src and then `extra` applied, initial temperatures
// resolved (analysis::resolve_initial_state). Throws InputError.
Scene load_scene(const SceneSource& src, const std::vector<std::string>& extra = {});

// Checkpoints of a run with an output folder.
struct Checkpointing {
  // A signal (or the stop flag) makes the ensemble write the checkpoint and stop; off: it
  // stops with nothing kept.
  bool on_signal = true;
  double every_s = 0;  // also every so many wall seconds (0: only on a signal)
  std::string path;    // empty: DIR/checkpoint.bin
};

// One run: the scene and everything about how it runs and what it writes. The CLI
// (app/commands.cpp: cli_run_request) and the Python module (python/core.cpp) each build one.
struct RunRequest {
  Scene scene;  // resolved (load_scene)
  // The folder every result file goes to (it must exist); empty: nothing is written, the
  // summary and results_out hold the numbers.
  std::string dir;
  // Replicas [first, last) of the ensemble; last < 0: scene.run.replicas. A part of the
  // ensemble is a shard: scene.toml, replicas.bin and a short summary.json, which merge combines.
  int first = 0, last = -1;
  int threads = 0;  // <= 0: default_threads()
  Checkpointing checkpoint;
  std::string resume_from;  // a checkpoint to continue from
  // Given: replicas [0, first) of this scene, already run (a finished folder grown with `run
  // --resume DIR --replicas N`, their cost in finished_cost). run_into runs only [first, last)
  // and analyses all of them as one ensemble: replica k keeps its stream, so the result is the
  // bits of the whole ensemble run at once.
  const std::vector<ReplicaResult>* finished = nullptr;
  analysis::Cost finished_cost;
  // run.target grows a whole ensemble in batches (not when resuming, not under MPI); false:
  // exactly run.replicas.
  bool grow = true;
  bool quiet = false;    // nothing on stderr but warnings
  bool progress = true;  // per-replica and analysis progress on stderr (never when quiet)
  // The stop flag the ensemble and the analysis poll. Null: the one SIGINT and SIGTERM set
  // (install_signal_handlers). The Python module passes its own (Ctrl-C in the interpreter).
  const std::atomic<bool>* stop = nullptr;
  // Absent: AnalysisOptions' defaults. Given: its toys, and summary.json records the analysis
  // under "analysis". Either way the resamples are the scene's observe.bootstrap (so scene.toml
  // and summary.json say what was done) and the threads the request's.
  std::optional<analysis::AnalysisOptions> analysis;
  // Given: write_outputs writes this summary instead of summarising again (its cost is
  // replaced by write_outputs' argument plus the seconds spent since).
  const analysis::Summary* summarized = nullptr;
  // false: the run's report without figures and report.html (the points of paper and cost,
  // whose own reports draw them; `roughgas report DIR` adds them).
  bool figures = true;
  // Given: the finished replicas' results are moved here (the Python module's CSV texts).
  std::vector<ReplicaResult>* results_out = nullptr;
  // Under MPI: the `roughgas run` command that recreates the scene, for the note listing what
  // a stopped distributed run misses.
  std::string rerun_command;

  int last_replica() const { return last < 0 ? scene.run.replicas : last; }
};

// A signal arrived after the simulation, during the analysis or the report (exit 4).
struct Interrupted : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct RunOutcome {
  analysis::Summary summary;
  bool interrupted = false;      // a checkpoint (or nothing) was written instead of results
  std::string checkpoint_error;  // interrupted, but the checkpoint could not be written
  // Interrupted without a checkpoint (a run growing toward run.target), what was kept instead.
  std::string kept;
};

// Under mpirun every rank computes; only rank 0 writes files and prints.
bool writer_rank();
// The worker threads of a request that does not say: one per core (fitting's
// default_thread_count), under mpirun the node's cores shared by its ranks.
int default_threads();
int thread_count(const RunRequest& req);
// Creates DIR and proves it is writable (InputError otherwise). The top folder of a command
// is claimed (locked and checked) with claim_output_folder (app/output_dir.hpp) instead.
void prepare_output_dir(const std::string& dir);

// Runs the request's replicas of its scene into req.dir and writes every result file there
// (none without a folder). Interrupted (the stop flag): returns with interrupted set and no
// result files. With run.target and req.grow (whole ensemble, no resume, not under MPI) the
// ensemble grows in batches from run.replicas until every target is met or run.max_replicas
// (analysis/target.hpp); summary.target says how. A shard writes scene.toml, replicas.bin and a
// short summary.json (no bootstrap, no report).
RunOutcome run_into(const RunRequest& req);

// The summary and every result file of finished replicas `results` of req.scene, into req.dir:
// scene.toml and replicas.bin first, then the CSVs, the report, and summary.json last.
analysis::Summary write_outputs(const RunRequest& req, std::span<const ReplicaResult> results,
                                const analysis::Cost& cost);

// summarize() of replicas `results` of req.scene with the request's threads, the scene's
// bootstrap and the progress line; a shard (replicas A:B of a larger ensemble) gets no
// bootstrap and no toys (merge makes them). Throws Interrupted on a signal.
analysis::Summary summarize_run(const RunRequest& req, std::span<const ReplicaResult> results);

// The CSVs, the report and summary.json (last) of a summarized run; returns the summary as
// written, with the report's seconds in cost.report_s and added to cost.wall_s (manifest.json
// quotes that total). A failure (a full disk) says what is kept: replicas.bin and scene.toml,
// from which `roughgas report DIR` finishes.
// A signal (or *interrupt, when given) during the report throws Interrupted before
// summary.json is written. show_progress: the "figures" phase on the progress line.
analysis::Summary write_run_files(const std::string& dir, const analysis::Summary& summary,
                                  std::span<const ReplicaResult> results, bool figures = true,
                                  const std::atomic<bool>* interrupt = nullptr,
                                  bool show_progress = false);

// One axis of a sweep: keys varied together, one tuple of values per point.
struct SweepAxis {
  std::vector<std::string> keys;
  std::vector<std::vector<std::string>> values;
};
struct SweepPlan {
  std::vector<SweepAxis> axes;    // a grid, first axis slowest
  std::vector<std::string> base;  // overrides before each point's own
  bool sets_win = false;          // the source's sets applied after the point's values (paper)
  std::string label;              // progress label prefix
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
// The axes of a sweep from (key, values) pairs, as --vary gives them: a key may be a
// comma-separated tuple varied together ("a,b=1:2,3:4" zips a and b). Throws InputError.
SweepPlan sweep_plan(const std::vector<std::pair<std::string, std::vector<std::string>>>& vary);

// A sweep: the scene source, the grid, the folder, and a request every point's run starts from
// (its scene and dir are the point's).
struct SweepRequest {
  SceneSource source;
  SweepPlan plan;
  std::string dir;
  RunRequest point;
  // Under MPI: the rerun command of point k (its overrides after the source's), for the note
  // of a stopped distributed sweep. Empty: none.
  std::function<std::string(const std::vector<std::string>& point)> rerun_command;
};
// Validates every point, then runs each into its folder (point_directories) and writes sweep.json,
// sweep.csv and the report. Returns nothing when interrupted (finished points stay).
std::optional<analysis::Sweep> run_sweep_into(const SweepRequest& req);

// Prints the headline numbers, the steady-state verdict (a line per tested observable) and
// where the results are (closing_line).
void print_summary_line(const analysis::Summary& summary, const std::string& dir);
// The last line of a run: the files it wrote in dir (a shard's are not a report's).
std::string closing_line(const analysis::Summary& summary, const std::string& dir);

// Set by SIGINT, SIGTERM and SIGHUP; a running ensemble checkpoints and stops.
void install_signal_handlers();
// The flag those signals set (every phase of every command polls it).
const std::atomic<bool>& stop_requested();
// Throws Interrupted ("interrupted during PHASE") once a signal arrived.
void throw_if_stopped(const std::string& phase);

}  // namespace roughgas::app
