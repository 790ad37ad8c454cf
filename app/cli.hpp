#pragma once
// The roughgas command line (CLI11) -> a plain struct; no I/O, no exit().
//
//   roughgas run SCENE [--replicas N | --replicas A:B] [--threads T] [--seed S] [--out DIR]
//                      [--set K=V]... [--quiet] [--checkpoint-every SECONDS] [--resume DIR]
//                      [--replace] [--target KEY=ERROR[%]]...
//   roughgas run [SCENE] --resume DIR --replicas N   (grows a finished run to N replicas)
//   roughgas sweep SCENE --vary KEY=V1,V2,...  (repeatable: grid)  [same options as run]
//   roughgas theory SCENE [--set K=V]... [--vary KEY=V1,V2,...]... [--out DIR] [--replace]
//   roughgas report DIR [--fit-range A:B] [--fit-method likelihood|least-squares] [--threads T]
//   roughgas merge OUT SHARD... [--replace]
//   roughgas cost SCENE [--target KEY=VALUE]... [same options as run]
//   roughgas paper --out DIR [--quick] [--threads T] [--replace]
//   roughgas --version | --help | COMMAND --help
#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "scene/input_error.hpp"
#include "scene/scene.hpp"

namespace roughgas::app {

struct CommandLine {
  // "run", "sweep", "theory", "report", "merge", "cost", "paper"; "help" or "version" when
  // help_text is set.
  std::string command;
  // Non-empty: print it on stdout and exit 0 (--help, COMMAND --help, --version).
  std::string help_text;

  std::string scene;  // run, sweep, theory, cost
  std::string dir;    // report DIR
  // --replicas N: the number of replicas (overrides run.replicas).
  std::optional<int> replicas;
  // --replicas A:B: only replicas A .. B-1 (half-open, 0-based) of the ensemble, for shards
  // that `merge` combines; 0 <= A < B.
  std::optional<std::pair<int, int>> replica_range;
  std::optional<int> threads;         // >= 1; absent: all cores
  std::optional<std::uint64_t> seed;  // overrides run.seed
  std::string out;                    // --out DIR; merge: OUT
  std::vector<std::string> sets;      // "KEY=VALUE" for parse_scene_file, in order
  // sweep --vary KEY=V1,V2,...: in order given; values split at top-level commas.
  std::vector<std::pair<std::string, std::vector<std::string>>> vary;
  bool quiet = false;
  double checkpoint_every = 0.0;    // seconds; 0 = no checkpoints
  std::string resume;               // --resume DIR
  std::vector<std::string> shards;  // merge SHARD...
  std::vector<Target> targets;      // cost --target KEY=ERROR or KEY=ERROR% (as run.target reads)
  // (run and sweep --target KEY=ERROR becomes the last of `sets`: run.target=["KEY=ERROR"])
  // report --fit-range A:B (x/σ, A < B) and --fit-method: re-fit from the saved histograms.
  bool refit = false;  // either was given ("--fit-range all": every bin, no window)
  std::optional<std::pair<double, double>> fit_window;
  std::optional<std::string> fit_method;  // "likelihood" or "least-squares"
  bool quick = false;                     // paper --quick
  // --replace (run, sweep, cost, merge, paper): the output folder may hold an earlier run,
  // whose files are removed first. Without it such a folder is refused.
  bool replace = false;
  // argv as given (argv[0] first): the holder named in the output folder's lock, the program
  // in the resume hint.
  std::vector<std::string> argv;
};

// argv[0] is the program name. Throws InputError (one line) on bad usage.
CommandLine parse_command_line(int argc, const char* const* argv);

// The version shown by --version: roughgas::version().
std::string version_string();

}  // namespace roughgas::app
