#include "ensemble/mpi/mpi_ensemble.hpp"

#include <fcntl.h>  // AT_FDCWD
#include <mpi.h>
#include <stdio.h>  // renameat2, RENAME_EXCHANGE (glibc >= 2.28)

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <deque>
#include <filesystem>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>
#include <thread>

#include "ensemble/scheduler.hpp"
#include "fitting/work_context.hpp"
#include "serial/bytes.hpp"

namespace roughgas::mpi {

namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

// Messages: worker -> 0: request (int), result (bytes), heartbeat (uint64 collisions), bye
// (int); 0 -> worker: assign (int[2] = job, replica; -1 = no more), stop (int).
enum Tag : int { kRequest = 1, kAssign, kResult, kHeartbeat, kStop, kBye };

bool g_initialized = false;
bool g_clean = false;  // this rank left the distributed run with every rank accounted for
bool g_lost = false;   // some rank stopped answering: MPI_Finalize could wait for it forever
int g_threads = 1;
bool g_agreed = false;  // this rank took part in the start agreement below

// Every rank takes part exactly once: at the start of the distributed run, or in
// Session::finish when it failed before (bad input, an output directory rank 0 cannot
// create). So either all ranks run, or none does and all can still finalize cleanly.
bool agree_to_start(bool ok) {
  g_agreed = true;
  int in = ok ? 1 : 0, all = 0;
  return MPI_Allreduce(&in, &all, 1, MPI_INT, MPI_MIN, MPI_COMM_WORLD) == MPI_SUCCESS && all == 1;
}

void check(int rc, const char* what) {
  if (rc == MPI_SUCCESS) return;
  char text[MPI_MAX_ERROR_STRING];
  int len = 0;
  MPI_Error_string(rc, text, &len);
  throw std::runtime_error(std::string("MPI ") + what + " failed: " + std::string(text, len));
}

double seconds_since(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

// A worker silent for this long (no heartbeat, which comes every second) is taken as lost.
double lost_after_s() {
  if (const char* s = std::getenv("ROUGHGAS_MPI_TIMEOUT")) {
    const double v = std::atof(s);
    if (v > 0) return v;
  }
  return 60.0;
}

struct Item {
  int job = -1, replica = -1;
  auto operator<=>(const Item&) const = default;
};

std::string range_text(int a, int b) {
  return std::to_string(a) + ":" + std::to_string(b);
}

// ---- worker ranks ---------------------------------------------------------------------------

void work(const std::vector<Job>& jobs, const EnsembleOptions& o) {
  const int slots = std::max(1, o.threads);
  ReplicaScheduler pool(slots);
  bool no_more = false, stopping = false, waiting = false;
  int assign[2] = {-1, -1};
  MPI_Request assign_req = MPI_REQUEST_NULL;
  auto last_beat = Clock::now() - std::chrono::hours(1);
  const auto send = [](const FinishedReplica& d) {
    ByteWriter w;
    w.put<std::int32_t>(d.job);
    write_result(w, d.result);
    check(MPI_Send(w.bytes().data(), static_cast<int>(w.bytes().size()), MPI_BYTE, 0, kResult,
                   MPI_COMM_WORLD),
          "send");
  };

  for (;;) {
    if (!waiting && !no_more && !stopping && pool.pending() < slots) {
      const int want = 1;
      check(MPI_Send(&want, 1, MPI_INT, 0, kRequest, MPI_COMM_WORLD), "send");
      check(MPI_Irecv(assign, 2, MPI_INT, 0, kAssign, MPI_COMM_WORLD, &assign_req), "irecv");
      waiting = true;
    }
    if (waiting) {
      int flag = 0;
      check(MPI_Test(&assign_req, &flag, MPI_STATUS_IGNORE), "test");
      if (flag) {
        waiting = false;
        if (assign[0] < 0) {
          no_more = true;
        } else if (!stopping) {
          const int job = assign[0], idx = assign[1];
          if (job >= static_cast<int>(jobs.size()) || idx < jobs[job].first ||
              idx >= jobs[job].last)
            throw std::runtime_error("malformed assignment from rank 0");
          pool.submit({jobs[job].scene, idx, job});
          continue;  // ask for the next one at once while slots are free
        }
      }
    }
    // Stopped unfinished replicas never come back: rank 0 lists them as missing.
    for (const auto& d : pool.collect(std::chrono::milliseconds(2))) send(d);
    int flag = 0;
    check(MPI_Iprobe(0, kStop, MPI_COMM_WORLD, &flag, MPI_STATUS_IGNORE), "iprobe");
    if (flag) {
      int dummy = 0;
      check(MPI_Recv(&dummy, 1, MPI_INT, 0, kStop, MPI_COMM_WORLD, MPI_STATUS_IGNORE), "recv");
    }
    if (!stopping && (flag || (o.interrupt && o.interrupt->load()))) {
      stopping = true;
      pool.cancel();
    }
    if ((no_more || stopping) && pool.pending() == 0 && !waiting) break;
    if (seconds_since(last_beat) >= 1.0) {
      last_beat = Clock::now();
      const std::uint64_t c = pool.collisions();
      check(MPI_Send(&c, 1, MPI_UINT64_T, 0, kHeartbeat, MPI_COMM_WORLD), "send");
    }
  }
  // Any that finished between the last collect and the check above.
  for (const auto& d : pool.collect(std::chrono::milliseconds(0))) send(d);
  const int bye = 0;
  check(MPI_Send(&bye, 1, MPI_INT, 0, kBye, MPI_COMM_WORLD), "send");
}

// ---- rank 0 ---------------------------------------------------------------------------------

class Coordinator {
 public:
  Coordinator(const std::vector<Job>& jobs, const EnsembleOptions& o)
      : jobs_(jobs), o_(o), pool_(std::max(1, o.threads)) {
    results_.resize(jobs.size());
    for (std::size_t j = 0; j < jobs.size(); ++j) {
      results_[j].resize(std::max(0, jobs[j].last - jobs[j].first));
      total_ += static_cast<int>(results_[j].size());
    }
    cursor_ = {0, jobs.empty() ? 0 : jobs[0].first};
    skip_empty_jobs();
  }

  DistributedRun run();

 private:
  struct Rank {
    bool retired = false, lost = false;
    Clock::time_point last_seen = Clock::now();
    std::uint64_t collisions = 0;
    std::set<Item> in_flight;
  };

  void skip_empty_jobs() {
    while (cursor_.job < static_cast<int>(jobs_.size()) &&
           cursor_.replica >= jobs_[cursor_.job].last) {
      ++cursor_.job;
      if (cursor_.job < static_cast<int>(jobs_.size())) cursor_.replica = jobs_[cursor_.job].first;
    }
  }
  bool has_item() const {
    return !closed_ && (!requeued_.empty() || cursor_.job < static_cast<int>(jobs_.size()));
  }
  std::optional<Item> take() {
    if (closed_) return std::nullopt;
    if (!requeued_.empty()) {
      const Item it = requeued_.front();
      requeued_.pop_front();
      return it;
    }
    if (cursor_.job >= static_cast<int>(jobs_.size())) return std::nullopt;
    const Item it = cursor_;
    ++cursor_.replica;
    skip_empty_jobs();
    return it;
  }
  void store(const Item& it, ReplicaResult r) {
    auto& slot = results_[it.job][it.replica - jobs_[it.job].first];
    if (slot) return;  // a rank taken for lost delivered after all: same bits, keep the first
    slot = std::move(r);
    ++done_;
  }
  void store_local(std::vector<FinishedReplica> finished) {
    for (auto& f : finished) store({f.job, f.result.index}, std::move(f.result));
  }
  void handle(const MPI_Status& st);
  void send_assign(int rank, std::optional<Item> it);
  void save_partial();
  std::string in_flight_text();

  // Only the main thread touches these; rank 0's own replicas run in pool_.
  const std::vector<Job>& jobs_;
  const EnsembleOptions& o_;
  std::vector<Rank> ranks_;
  std::vector<int> pending_;  // ranks waiting for an item while none was free
  std::vector<std::vector<std::optional<ReplicaResult>>> results_;
  Item cursor_;
  std::deque<Item> requeued_;  // in flight on a lost rank: handed out again first
  bool closed_ = false;        // nothing more will be handed out
  int done_ = 0, total_ = 0;
  std::string reason_;
  ReplicaScheduler pool_;  // last: its threads stop before the rest goes
};

void Coordinator::send_assign(int rank, std::optional<Item> it) {
  const int msg[2] = {it ? it->job : -1, it ? it->replica : -1};
  if (MPI_Send(msg, 2, MPI_INT, rank, kAssign, MPI_COMM_WORLD) != MPI_SUCCESS) {
    ranks_[rank].lost = ranks_[rank].retired = true;
    g_lost = true;
    if (it) requeued_.push_front(*it);
    return;
  }
  if (it) ranks_[rank].in_flight.insert(*it);
}

void Coordinator::handle(const MPI_Status& st) {
  const int src = st.MPI_SOURCE;
  auto& rk = ranks_[src];
  rk.last_seen = Clock::now();
  switch (st.MPI_TAG) {
    case kRequest: {
      int want = 0;
      check(MPI_Recv(&want, 1, MPI_INT, src, kRequest, MPI_COMM_WORLD, MPI_STATUS_IGNORE), "recv");
      if (closed_ || rk.lost) {
        send_assign(src, std::nullopt);
      } else if (auto it = take()) {
        send_assign(src, it);
      } else {
        pending_.push_back(src);  // answered when an item is requeued or the run closes
      }
      break;
    }
    case kResult: {
      int n = 0;
      check(MPI_Get_count(&st, MPI_BYTE, &n), "get_count");
      std::vector<std::byte> buf(n);
      check(MPI_Recv(buf.data(), n, MPI_BYTE, src, kResult, MPI_COMM_WORLD, MPI_STATUS_IGNORE),
            "recv");
      ByteReader r(buf);
      const int job = r.get<std::int32_t>();
      auto res = read_result(r);
      if (job < 0 || job >= static_cast<int>(jobs_.size()) || res.index < jobs_[job].first ||
          res.index >= jobs_[job].last || !r.done())
        throw std::runtime_error("malformed result from rank " + std::to_string(src));
      rk.in_flight.erase({job, res.index});
      store({job, res.index}, std::move(res));
      break;
    }
    case kHeartbeat:
      check(MPI_Recv(&rk.collisions, 1, MPI_UINT64_T, src, kHeartbeat, MPI_COMM_WORLD,
                     MPI_STATUS_IGNORE),
            "recv");
      break;
    case kBye: {
      int dummy = 0;
      check(MPI_Recv(&dummy, 1, MPI_INT, src, kBye, MPI_COMM_WORLD, MPI_STATUS_IGNORE), "recv");
      rk.retired = true;
      break;
    }
    default:
      throw std::runtime_error("unexpected MPI message tag " + std::to_string(st.MPI_TAG));
  }
}

std::string Coordinator::in_flight_text() {
  std::string out;
  const auto add = [&](int rank, const std::set<Item>& items) {
    if (items.empty()) return;
    out += (out.empty() ? "" : "; ") + std::string("rank ") + std::to_string(rank) + ":";
    for (const auto& it : items)
      out += " " + (jobs_.size() > 1 ? "point " + std::to_string(it.job) + " " : std::string()) +
             "replica " + std::to_string(it.replica);
  };
  std::set<Item> local;
  for (const auto& j : pool_.unfinished()) local.insert({j.job, j.index});
  add(0, local);
  for (std::size_t r = 1; r < ranks_.size(); ++r) add(static_cast<int>(r), ranks_[r].in_flight);
  return out.empty() ? "none" : out;
}

// Finished replicas of each job as shards `merge` accepts: one per contiguous finished range,
// DIR/partial/replicas-A-B/replicas.bin, next to the resolved scene and a note (MISSING.txt)
// with the commands that complete the result.
void Coordinator::save_partial() {
  for (std::size_t j = 0; j < jobs_.size(); ++j) {
    const auto& job = jobs_[j];
    const auto& res = results_[j];
    if (job.dir.empty() || std::none_of(res.begin(), res.end(), [](auto& r) { return bool(r); }))
      continue;
    // The new save is built whole in DIR/.partial.tmp-stage and then swapped with DIR/partial in
    // one atomic step, so a process killed at any instant (mpirun ends the ranks soon after its
    // SIGTERM) leaves either the previous complete save or this one, never a half-written one.
    const fs::path part = fs::path(job.dir) / "partial";
    // (named as a temporary of "partial", which output folders recognise)
    const fs::path stage = fs::path(job.dir) / ".partial.tmp-stage";
    std::error_code ec;
    fs::remove_all(stage, ec);  // a save that was itself cut short
    fs::create_directories(stage);
    const auto staged = [&](const fs::path& p) { return stage / p.lexically_relative(part); };
    // Named as the scene, so a run of this file records the same fingerprint.
    const std::string scene_file = (part / (job.scene->name + ".toml")).string();
    write_text_atomic(staged(scene_file).string(), job.fingerprint);
    std::vector<std::pair<int, int>> have, missing;
    for (int i = job.first; i < job.last;) {
      const bool ok = res[i - job.first].has_value();
      int k = i;
      while (k < job.last && res[k - job.first].has_value() == ok) ++k;
      (ok ? have : missing).emplace_back(i, k);
      i = k;
    }
    for (const auto& [a, b] : have) {
      const fs::path shard =
          staged(part / ("replicas-" + std::to_string(a) + "-" + std::to_string(b)));
      fs::create_directories(shard);
      std::vector<ReplicaResult> rs;
      for (int i = a; i < b; ++i) rs.push_back(*res[i - job.first]);
      save_results((shard / "replicas.bin").string(), job.fingerprint, a, b, rs);
      write_text_atomic((shard / "scene.toml").string(), job.fingerprint);
    }
    std::string note = "Replicas " + range_text(job.first, job.last) +
                       " of this ensemble were run over MPI ranks and did not all finish; saved " +
                       reason_ + ".\n";
    note += "Finished:";
    for (const auto& [a, b] : have) note += " " + range_text(a, b);
    note += "\nMissing:";
    for (const auto& [a, b] : missing) note += " " + range_text(a, b);
    note += "\n\nComplete the result (any machine, with or without mpirun):\n";
    const std::string rerun = job.rerun.empty() ? "roughgas run " + scene_file : job.rerun;
    for (const auto& [a, b] : missing)
      note += "  " + rerun + " --replicas " + range_text(a, b) + " --out " +
              (part / ("replicas-" + std::to_string(a) + "-" + std::to_string(b))).string() + "\n";
    note += "  roughgas merge " + job.dir + " " + (part / "replicas-*").string() + "\n";
    if (job.first != 0 || job.last != job.scene->run.replicas)
      note += "(merge needs shards covering all " + std::to_string(job.scene->run.replicas) +
              " replicas: add the other shards of the ensemble)\n";
    write_text_atomic((stage / "MISSING.txt").string(), note);
    // Swap: the previous save (if any) ends up in the stage and is removed.
    if (renameat2(AT_FDCWD, stage.c_str(), AT_FDCWD, part.c_str(), RENAME_EXCHANGE) == 0) {
      fs::remove_all(stage, ec);
    } else if (errno == ENOENT) {
      fs::rename(stage, part);  // the first save
    } else {
      throw std::runtime_error("cannot replace " + part.string() + ": " + std::strerror(errno));
    }
  }
}

DistributedRun Coordinator::run() {
  const auto t_start = Clock::now();
  int size = 1;
  MPI_Comm_size(MPI_COMM_WORLD, &size);
  ranks_.resize(size);
  ranks_[0].retired = true;  // rank 0 is this thread
  const double lost_s = lost_after_s();
  bool stopping = false;
  auto last_save = Clock::now(), last_progress = Clock::now();

  const auto report = [&] {
    if (!o_.on_progress) return;
    Progress p;
    p.total = total_;
    p.done = done_;
    p.collisions = pool_.collisions();
    for (const auto& rk : ranks_) p.collisions += rk.collisions;
    p.elapsed_s = seconds_since(t_start);
    o_.on_progress(p);
  };

  for (;;) {
    bool any = false;
    for (;;) {
      int flag = 0;
      MPI_Status st;
      check(MPI_Iprobe(MPI_ANY_SOURCE, MPI_ANY_TAG, MPI_COMM_WORLD, &flag, &st), "iprobe");
      if (!flag) break;
      any = true;
      handle(st);
    }
    // Rank 0's own replicas; with no message to handle, this is where the loop waits.
    store_local(pool_.collect(std::chrono::milliseconds(any ? 0 : 1)));
    // A rank gone silent: what it had in flight is handed out again (same bits wherever it
    // runs), so the result still completes. Open MPI usually ends the whole job first.
    for (int r = 1; r < size; ++r) {
      auto& rk = ranks_[r];
      if (rk.retired || seconds_since(rk.last_seen) < lost_s) continue;
      rk.lost = rk.retired = true;
      g_lost = true;
      std::string items;
      for (const auto& it : rk.in_flight) items += " " + std::to_string(it.replica);
      std::fprintf(stderr,
                   "roughgas: rank %d silent for %.0f s, taken as lost; in flight there:%s (%s)\n",
                   r, lost_s, items.empty() ? " none" : items.c_str(),
                   stopping ? "missing" : "rerun on the other ranks");
      if (!stopping)
        for (const auto& it : rk.in_flight) requeued_.push_back(it);
      rk.in_flight.clear();
      std::erase(pending_, r);
    }
    if (!stopping && o_.interrupt && o_.interrupt->load()) {
      // Save first: when a rank dies, mpirun sends SIGTERM and SIGKILL shortly after.
      stopping = true;
      // mpirun forwards SIGINT/SIGTERM, and sends SIGTERM to all when one rank dies.
      reason_ = "when interrupted by a signal; in flight: " + in_flight_text();
      save_partial();
      pool_.cancel();
      closed_ = true;
      for (int r = 1; r < size; ++r)
        if (!ranks_[r].retired) {
          const int s = 0;
          MPI_Send(&s, 1, MPI_INT, r, kStop, MPI_COMM_WORLD);
        }
    }
    if (done_ == total_) closed_ = true;
    // Waiting ranks first, then rank 0's own threads, each topped up to one item per thread.
    while (!pending_.empty() && (closed_ || has_item())) {
      const int r = pending_.front();
      pending_.erase(pending_.begin());
      send_assign(r, take());
    }
    while (pool_.pending() < pool_.threads() && has_item()) {
      const Item it = *take();
      pool_.submit({jobs_[it.job].scene, it.replica, it.job});
    }
    const bool finished =
        closed_ && pool_.pending() == 0 &&
        std::all_of(ranks_.begin(), ranks_.end(), [](const Rank& r) { return r.retired; });
    if (finished) break;
    if (!stopping && o_.checkpoint_every_s > 0 &&
        seconds_since(last_save) >= o_.checkpoint_every_s) {
      last_save = Clock::now();
      reason_ = "while running (a periodic save); in flight: " + in_flight_text();
      save_partial();
    }
    if (seconds_since(last_progress) >= o_.progress_interval_s) {
      last_progress = Clock::now();
      report();
    }
  }
  // Those that finished between the last collect and the check above.
  store_local(pool_.collect(std::chrono::milliseconds(0)));
  report();

  DistributedRun out;
  out.writer = true;
  out.complete = done_ == total_;
  // Again with what arrived while stopping (replicas that finished after the first save).
  if (!out.complete) save_partial();
  const double wall = seconds_since(t_start);
  for (std::size_t j = 0; j < jobs_.size(); ++j) {
    EnsembleRun run;
    run.wall_s = wall;
    const bool full =
        std::all_of(results_[j].begin(), results_[j].end(), [](auto& r) { return bool(r); });
    if (full)
      for (auto& r : results_[j]) run.results.push_back(std::move(*r));
    else
      run.interrupted = true;
    out.runs.push_back(std::move(run));
  }
  if (out.complete) {
    std::error_code ec;
    for (const auto& job : jobs_)
      if (!job.dir.empty()) {
        fs::remove_all(fs::path(job.dir) / "partial", ec);
        fs::remove_all(fs::path(job.dir) / ".partial.tmp-stage", ec);
      }
  } else {
    out.failure = "the distributed run stopped before every replica finished (state saved " +
                  reason_ +
                  "); finished replicas are saved as shards in DIR/partial, and "
                  "DIR/partial/MISSING.txt lists the missing ones with the commands that "
                  "complete the result, for DIR =";
    for (const auto& job : jobs_)
      if (!job.dir.empty()) out.failure += " " + job.dir;
  }
  return out;
}

}  // namespace

Session::Session(int& argc, char**& argv) {
  // Started without mpirun/srun: stay a plain process, like the default build (a singleton
  // MPI_Init costs over half a second and takes signals before our handlers are in place).
  bool launched = false;
  for (const char* v : {"OMPI_COMM_WORLD_SIZE", "PMIX_RANK", "PMI_RANK", "PMI_SIZE"})
    launched = launched || std::getenv(v) != nullptr;
  if (!launched) return;
  int provided = 0;
  // Only each rank's main thread calls MPI; replicas run on other threads.
  if (MPI_Init_thread(&argc, &argv, MPI_THREAD_FUNNELED, &provided) != MPI_SUCCESS) return;
  g_initialized = true;
  // Errors come back as codes, so rank 0 can treat a failed send as a lost rank.
  MPI_Comm_set_errhandler(MPI_COMM_WORLD, MPI_ERRORS_RETURN);
  // Collective, so done once here where every rank passes.
  MPI_Comm node;
  int local = 1;
  if (MPI_Comm_split_type(MPI_COMM_WORLD, MPI_COMM_TYPE_SHARED, 0, MPI_INFO_NULL, &node) ==
      MPI_SUCCESS) {
    MPI_Comm_size(node, &local);
    MPI_Comm_free(&node);
  }
  g_threads = std::max(1, fitting::default_thread_count() / local);
}

Session::~Session() {
  if (g_initialized && !finished_) MPI_Abort(MPI_COMM_WORLD, 1);
}

int Session::finish(int exit_code) {
  finished_ = true;
  if (!g_initialized) return exit_code;
  std::fflush(stdout);
  std::fflush(stderr);
  // Finalize waits for every rank; after a failure outside the protocol or a lost rank, some
  // rank may never get there, so the job is ended instead.
  if (world_size() > 1 && !g_agreed) {
    agree_to_start(exit_code == 0);
    g_clean = true;
  }
  if (world_size() > 1 && (g_lost || (exit_code != 0 && !g_clean)))
    MPI_Abort(MPI_COMM_WORLD, exit_code);
  // Wait at a non-blocking barrier with sleeps: a blocking one spins and would take CPU from
  // rank 0 while it analyzes and writes.
  MPI_Request req;
  if (MPI_Ibarrier(MPI_COMM_WORLD, &req) == MPI_SUCCESS) {
    for (int flag = 0; !flag;) {
      if (MPI_Test(&req, &flag, MPI_STATUS_IGNORE) != MPI_SUCCESS) break;
      if (!flag) std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
  }
  MPI_Finalize();
  return exit_code;
}

int world_rank() {
  int r = 0;
  if (g_initialized) MPI_Comm_rank(MPI_COMM_WORLD, &r);
  return r;
}

int world_size() {
  int s = 1;
  if (g_initialized) MPI_Comm_size(MPI_COMM_WORLD, &s);
  return s;
}

int default_threads() {
  return g_threads;
}

DistributedRun run_distributed(const std::vector<Job>& jobs, const EnsembleOptions& options) {
  g_clean = false;
  DistributedRun out;
  if (!agree_to_start(true)) {
    g_clean = true;
    if (world_rank() == 0)
      throw std::runtime_error("another rank failed before the distributed run started");
    return out;  // that rank has said why
  }
  if (world_rank() == 0) {
    Coordinator c(jobs, options);
    out = c.run();
  } else {
    work(jobs, options);
  }
  g_clean = !g_lost;
  return out;
}

}  // namespace roughgas::mpi
