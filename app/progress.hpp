#pragma once
// What a run says on stderr while it works: the estimate before it starts, then one progress
// line that names its phase. On a terminal the line is redrawn in place; in a log a plain line
// is printed at each new phase and at most every 10 s within one.
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "analysis/summary.hpp"
#include "ensemble/ensemble.hpp"
#include "scene/scene.hpp"

namespace roughgas::app {

// The phases of a run, in the order they come. A new phase is a row here and in kPhaseLabels
// (progress.cpp) and a call of progress_line with it.
enum class Phase { prepare, equilibrate, sample, analyse, bootstrap, figures };
// "prepare", "equilibrate", "sample", "analyse", "bootstrap", "figures": each progress line starts with it.
std::string_view phase_label(Phase phase);

// One progress line "PHASE: DETAIL". `last`: the phase's final line (printed even in a log).
void progress_line(bool quiet, Phase phase, std::string_view detail, bool last = false);
// Ends a redrawn line (a terminal), so that what follows starts on a line of its own.
void end_progress_line(bool quiet);

// The ensemble's progress: prepare (initial states being built, before the first collision),
// equilibrate or sample (from the collisions the running replicas have
// made against the equilibration's share of theirs), replicas done, rate and ETA.
class EnsembleProgress {
 public:
  EnsembleProgress(bool quiet, const Scene& scene, int replicas, int threads);
  void operator()(const Progress& p);

 private:
  bool quiet_;
  double per_replica_ = 0, equilibrate_share_ = 0;  // collisions of one replica; eq fraction
  int threads_ = 1;
};

// The analysis' steps (AnalysisOptions::progress): a bootstrap is adaptive, so it says how many
// resamples it made of at most how many, never "0/1999" then "250/250".
void analysis_progress(bool quiet, std::string_view step, int done, int total);

// Before a run: one line with the collisions, the estimated simulation time on `threads` threads
// (from the rate measured per thread at this N, docs/performance.md) and the peak memory.
std::string estimate_line(const Scene& scene, int replicas, int threads);
// The collisions per second of one thread at N disks that the estimate assumes.
double assumed_rate_per_thread(int N);

// The steady-state verdict for the console: the verdict, then one short line per tested
// observable (the Student-t thresholds and blocking notes left to summary.json and the report).
std::vector<std::string> steady_state_lines(const analysis::SteadyStateVerdict& v);

}  // namespace roughgas::app
