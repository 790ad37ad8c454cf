#pragma once
// The one replica scheduler: replica jobs run on a fixed pool of threads. Used by run_ensemble
// (all replicas of one range) and by the MPI build for the replicas handed to its rank.
//
// Determinism: a job is (scene, replica index), and replica k of seed S always runs the stream
// (S, k) from the same start (or from a restored ReplicaRun), so its result does not depend on
// the thread, the thread count or the order in which jobs ran. Results come back tagged with
// (job, index) for the caller to store by index; their delivery order is not deterministic.
//
// Only the calling thread talks to the scheduler (submit, pause, collect, ...); it polls
// collect() and does its own timing (interrupt flag, periodic checkpoint, progress callback),
// so a callback never runs on a replica thread. A replica notices pause() or cancel() only at
// ReplicaRun::run's checks (every few milliseconds of simulation work).
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <thread>
#include <utility>
#include <vector>

#include "ensemble/replica.hpp"

namespace roughgas {

// One replica to run: replica `index` of *scene, i.e. the stream (scene->run.seed, index).
// `job` is the caller's tag (which of several ensembles it belongs to); 0 when there is one.
struct ReplicaJob {
  const Scene* scene = nullptr;
  int index = 0;
  int job = 0;
};

struct FinishedReplica {
  int job = 0;
  // result.index is the replica. A replica that throws comes back as a result with status
  // "failed: ...", so one bad replica does not end the others.
  ReplicaResult result;
};

class ReplicaScheduler {
 public:
  explicit ReplicaScheduler(int threads);  // at least one thread
  ~ReplicaScheduler();                     // cancel() and join
  ReplicaScheduler(const ReplicaScheduler&) = delete;
  ReplicaScheduler& operator=(const ReplicaScheduler&) = delete;

  // Queues a fresh replica after every queued one (fresh replicas start in submission order).
  void submit(const ReplicaJob& job);
  // Queues a replica restored from a checkpoint. Parked replicas (these, and those stopped by
  // pause()) are continued before any fresh one, lowest (job, index) first.
  void submit(const ReplicaJob& job, ReplicaRun paused);

  // Running replicas stop at their next check and are parked; nothing starts until resume().
  // Returns at once; wait_stopped() waits until no replica runs.
  void pause();
  void wait_stopped();
  void resume();
  // Pauses for good and drops every replica not finished yet (queued, parked or running once it
  // stops). Replicas that finish before noticing still come back from collect().
  void cancel();

  // The replicas finished since the last call, waiting up to `wait` for one when there is none.
  std::vector<FinishedReplica> collect(std::chrono::milliseconds wait);

  int threads() const { return static_cast<int>(pool_.size()); }
  int running() const;
  // Submitted and not finished yet: queued, parked or running (not dropped by cancel()).
  int pending() const;
  // Those replicas, in (job, index) order.
  std::vector<ReplicaJob> unfinished() const;
  // Collisions of every replica of this scheduler so far, finished or not (for progress).
  std::uint64_t collisions() const;
  // Disks of the replicas whose initial state is being built now (for progress).
  std::uint64_t preparing_disks() const { return preparing_.load(std::memory_order_relaxed); }

  // While paused and nothing runs, what a checkpoint holds besides the finished results:
  // the parked replicas in (job, index) order, and the fresh ones still queued, in order.
  std::vector<std::pair<ReplicaJob, const ReplicaRun*>> parked() const;
  std::vector<ReplicaJob> queued() const;

 private:
  struct Task {
    ReplicaJob job;
    std::optional<ReplicaRun> run;  // empty until a fresh replica starts
    std::unique_ptr<std::atomic<std::uint64_t>> collisions =
        std::make_unique<std::atomic<std::uint64_t>>(0);
  };
  using Key = std::pair<int, int>;  // (job, index)
  static Key key(const ReplicaJob& j) { return {j.job, j.index}; }
  void thread_main();

  mutable std::mutex mu_;
  std::condition_variable work_cv_;  // replica threads wait here for a task
  std::condition_variable done_cv_;  // the calling thread waits here for results
  std::deque<Task> fresh_;
  std::map<Key, Task> parked_;
  struct Running {
    ReplicaJob job;
    const std::atomic<std::uint64_t>* collisions;
  };
  std::map<Key, Running> running_;
  std::vector<FinishedReplica> finished_;
  std::uint64_t finished_collisions_ = 0;
  std::atomic<bool> stop_{false};  // what running replicas check
  std::atomic<std::uint64_t> preparing_{0};
  bool paused_ = false, cancelled_ = false, shutdown_ = false;
  std::vector<std::jthread> pool_;
};

}  // namespace roughgas
