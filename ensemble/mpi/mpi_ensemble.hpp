#pragma once
// Replicas distributed over MPI ranks (the optional -DROUGHGAS_MPI=ON build).
//
// Rank 0 coordinates and computes: it hands out (job, replica) items one at a time to whichever
// rank asks (replicas differ in cost, so the assignment is dynamic), runs items on its own
// threads too, and stores every result by replica index. A replica's result depends only on
// (scene, seed, index), never on the rank or thread that ran it, so the combined result is
// bit-identical to the single-process run for any number of ranks. Only rank 0 returns results
// and writes files; MPI calls are made from the main thread of each rank only (FUNNELED).
#include <string>
#include <utility>
#include <vector>

#include "ensemble/ensemble.hpp"

namespace roughgas::mpi {

// MPI_Init_thread on construction; finish() shuts MPI down: MPI_Finalize when every rank is
// known to reach it, MPI_Abort otherwise (a failure before or during the distributed run, or a
// lost rank), so no rank waits forever for one that is gone.
class Session {
 public:
  Session(int& argc, char**& argv);
  ~Session();
  Session(const Session&) = delete;
  Session& operator=(const Session&) = delete;
  int finish(int exit_code);  // returns exit_code (when it returns at all)

 private:
  bool finished_ = false;
};

int world_rank();
int world_size();  // 1 when MPI was not initialized
// Threads per rank when --threads is not given: the cores of this node shared among the ranks
// placed on it.
int default_threads();

// One ensemble of a distributed run: replicas [first, last) of scene.
struct Job {
  const Scene* scene = nullptr;
  int first = 0, last = 0;
  std::string fingerprint;  // what replicas.bin records (scene_to_toml of scene)
  std::string dir;          // where rank 0 saves finished replicas if the run stops early
  // `roughgas run ...` recreating this scene exactly (same fingerprint, name and source), to
  // which the note about missing replicas appends --replicas A:B --out SHARD.
  std::string rerun;
};

struct DistributedRun {
  bool writer = false;            // rank 0: the results below are valid, write them
  std::vector<EnsembleRun> runs;  // one per job (rank 0 only), replica order
  bool complete = true;           // every replica of every job has a result
  // Not complete: what happened, which replicas are missing, where the finished ones were
  // saved and the commands that complete the result (one paragraph for stderr).
  std::string failure;
};

// Runs all jobs over all ranks; collective: every rank calls it with the same jobs.
// options.first/last are ignored (each job has its range); options.threads is per rank;
// options.interrupt stops the run, after which rank 0 saves the finished replicas as shards;
// options.checkpoint_every_s > 0 also saves them periodically.
DistributedRun run_distributed(const std::vector<Job>& jobs, const EnsembleOptions& options);

}  // namespace roughgas::mpi
