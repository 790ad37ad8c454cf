#pragma once
// Replicas of one scene across a pool of threads. Replica k of seed S always gets the stream
// (S, k), and results are stored by replica index, so the outcome does not depend on the
// thread count or on scheduling. Can pause into a checksummed checkpoint and resume from it.
#include <atomic>
#include <cstdint>
#include <functional>
#include <span>
#include <string>
#include <vector>

#include "ensemble/replica.hpp"

namespace roughgas {

struct Progress {
  int done = 0, total = 0;
  std::uint64_t collisions = 0;  // so far, all replicas of this run
  std::uint64_t preparing_disks = 0;  // disks of the replicas being prepared now
  double elapsed_s = 0;
};

struct EnsembleOptions {
  int first = 0, last = 0;  // replicas [first, last) of the ensemble
  int threads = 1;
  double checkpoint_every_s = 0;  // 0: only on interrupt
  std::string checkpoint_path;    // empty: never checkpoint
  std::string fingerprint;        // identifies scene + seed; a checkpoint must match it
  const std::atomic<bool>* interrupt = nullptr;      // e.g. set by SIGINT/SIGTERM
  std::function<void(const Progress&)> on_progress;  // called from the calling thread
  // A periodic checkpoint that could not be written (a full disk): the run goes on, the
  // previous checkpoint stays, and this is told why (from the calling thread). A checkpoint
  // asked for by an interrupt that fails ends the run with std::runtime_error instead.
  std::function<void(const std::string&)> on_warning;
  double progress_interval_s = 1.0;
};

struct EnsembleRun {
  std::vector<ReplicaResult> results;  // replica order, first..last-1
  bool interrupted = false;            // a checkpoint was written instead of a result
  double wall_s = 0;
};

// Runs (or, with resume_from, continues) the ensemble. Throws std::runtime_error for a
// checkpoint that is corrupt or belongs to another scene, and InputError (before allocating
// anything) when the run cannot fit in memory (ensemble/memory.hpp).
EnsembleRun run_ensemble(const Scene& scene, const EnsembleOptions& options,
                         const std::string& resume_from = {});

// Saved replica results (DIR/replicas.bin): what `merge` and `report` rebuild from.
void save_results(const std::string& path, const std::string& fingerprint, int first, int last,
                  std::span<const ReplicaResult> results);
struct SavedResults {
  std::string fingerprint;
  int first = 0, last = 0;
  std::vector<ReplicaResult> results;
};
SavedResults load_results(const std::string& path);  // throws std::runtime_error
// load_results on the file's bytes (the fuzz target reports/fuzz_results.cpp feeds it).
SavedResults parse_results(std::span<const std::byte> file);

}  // namespace roughgas
