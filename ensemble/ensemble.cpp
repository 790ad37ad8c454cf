#include "ensemble/ensemble.hpp"

#include <algorithm>
#include <chrono>
#include <map>
#include <optional>
#include <stdexcept>

#include "ensemble/memory.hpp"
#include "ensemble/scheduler.hpp"
#include "serial/bytes.hpp"

namespace roughgas {

namespace {

constexpr std::string_view kCheckpointMagic = "roughgas-checkpoint";
constexpr std::string_view kResultsMagic = "roughgas-replicas";
// 2: ReplicaResult::shape_blocks; 3: interval time averages, kick cycle, engine checkpoint 5;
// 4: the mean squared displacement in StructureData; 5: Moments keep M5 and M6.
constexpr std::uint32_t kFormat = 5;

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

// The finished results by index - first, plus (in the scheduler) what is parked or queued.
struct State {
  std::vector<std::optional<ReplicaResult>> results;
  int done = 0;
};

void store(const EnsembleOptions& o, State& st, std::vector<FinishedReplica> finished) {
  for (auto& f : finished) {
    st.results[f.result.index - o.first] = std::move(f.result);
    ++st.done;
  }
}

// Written while the scheduler is paused and nothing runs.
void write_checkpoint(const EnsembleOptions& o, const State& st, const ReplicaScheduler& pool) {
  const auto queued = pool.queued();
  const auto parked = pool.parked();
  ByteWriter w;
  w.put_string(o.fingerprint);
  w.put<std::int32_t>(o.first);
  w.put<std::int32_t>(o.last);
  // Fresh replicas are queued in index order, so those never started are [next_new, last).
  w.put<std::int32_t>(queued.empty() ? o.last : queued.front().index);
  std::int32_t finished = 0;
  for (const auto& r : st.results) finished += r.has_value();
  w.put(finished);
  for (const auto& r : st.results)
    if (r) write_result(w, *r);
  w.put<std::int32_t>(static_cast<std::int32_t>(parked.size()));
  for (const auto& [job, run] : parked) {
    w.put<std::int32_t>(job.index);
    run->save(w);
  }
  write_file_atomic(o.checkpoint_path, frame(kCheckpointMagic, kFormat, w.bytes()));
}

struct Restored {
  int next_new = 0;
  std::map<int, ReplicaRun> parked;
};

Restored read_checkpoint(const std::string& path, const Scene& scene, const EnsembleOptions& o,
                         State& st) {
  const auto file = read_file_bytes(path);
  ByteReader r(unframe(kCheckpointMagic, kFormat, file));
  if (r.get_string() != o.fingerprint)
    throw std::runtime_error("checkpoint " + path + " belongs to another scene or seed");
  const int first = r.get<std::int32_t>(), last = r.get<std::int32_t>();
  if (first != o.first || last != o.last)
    throw std::runtime_error("checkpoint " + path + " covers replicas " + std::to_string(first) +
                             ":" + std::to_string(last) + ", not the requested range");
  Restored out;
  out.next_new = r.get<std::int32_t>();
  const int finished = r.get<std::int32_t>();
  for (int i = 0; i < finished; ++i) {
    auto res = read_result(r);
    if (res.index < first || res.index >= last) throw std::runtime_error("bad replica index");
    st.results[res.index - first] = std::move(res);
    ++st.done;
  }
  const int parked = r.get<std::int32_t>();
  for (int i = 0; i < parked; ++i) {
    const int idx = r.get<std::int32_t>();
    if (idx < first || idx >= last) throw std::runtime_error("bad replica index");
    auto run = ReplicaRun::load(scene, r);
    if (run.result().index != idx) throw std::runtime_error("bad replica index");
    out.parked.emplace(idx, std::move(run));
  }
  if (!r.done()) throw std::runtime_error("trailing data in checkpoint");
  return out;
}

}  // namespace

EnsembleRun run_ensemble(const Scene& scene, const EnsembleOptions& o,
                         const std::string& resume_from) {
  const auto t_start = Clock::now();
  const int total = o.last - o.first;
  State st;
  st.results.resize(total);
  // What cannot fit in memory is refused before anything is allocated (InputError: exit 2).
  check_memory(scene, std::min(o.threads, total), total);
  Restored restored;
  restored.next_new = o.first;
  if (!resume_from.empty()) restored = read_checkpoint(resume_from, scene, o, st);

  ReplicaScheduler pool(std::min(o.threads, total - st.done));
  for (auto& [idx, run] : restored.parked) pool.submit({&scene, idx}, std::move(run));
  for (int i = restored.next_new; i < o.last; ++i) pool.submit({&scene, i});

  EnsembleRun out;
  auto last_checkpoint = Clock::now();
  auto last_progress = Clock::now();
  const auto report = [&] {
    if (!o.on_progress) return;
    Progress p;
    p.total = total;
    p.done = st.done;
    p.collisions = pool.collisions();
    p.preparing_disks = pool.preparing_disks();
    p.elapsed_s = seconds_since(t_start);
    o.on_progress(p);
  };

  while (st.done < total) {
    store(o, st, pool.collect(std::chrono::milliseconds(100)));
    if (st.done == total) break;
    const bool interrupted = o.interrupt && o.interrupt->load();
    if (interrupted ||
        (o.checkpoint_every_s > 0 && seconds_since(last_checkpoint) >= o.checkpoint_every_s)) {
      // Every running replica parks at its next check; the checkpoint holds them, the
      // finished results and where the fresh ones start.
      pool.pause();
      pool.wait_stopped();
      store(o, st, pool.collect(std::chrono::milliseconds(0)));
      if (st.done == total) break;  // all finished while stopping: nothing to resume
      if (!o.checkpoint_path.empty()) {
        try {
          write_checkpoint(o, st, pool);
        } catch (const std::runtime_error& e) {
          if (interrupted) throw;  // the checkpoint was the point of stopping
          if (o.on_warning)
            o.on_warning(std::string("periodic checkpoint not written (") + e.what() +
                         "); the run goes on, the previous checkpoint (if any) stays");
        }
        last_checkpoint = Clock::now();
      }
      if (interrupted) {
        out.interrupted = true;
        break;
      }
      pool.resume();
      continue;
    }
    if (seconds_since(last_progress) >= o.progress_interval_s) {
      last_progress = Clock::now();
      report();
    }
  }
  pool.cancel();
  report();
  out.wall_s = seconds_since(t_start);
  if (!out.interrupted) {
    out.results.reserve(total);
    for (auto& r : st.results) out.results.push_back(std::move(*r));
  }
  return out;
}

void save_results(const std::string& path, const std::string& fingerprint, int first, int last,
                  std::span<const ReplicaResult> results) {
  write_file_atomic(path, frame_written(kResultsMagic, kFormat, [&](ByteWriter& w) {
                      w.put_string(fingerprint);
                      w.put<std::int32_t>(first);
                      w.put<std::int32_t>(last);
                      w.put<std::int32_t>(static_cast<std::int32_t>(results.size()));
                      for (const auto& r : results) write_result(w, r);
                    }));
}

SavedResults load_results(const std::string& path) {
  return parse_results(read_file_bytes(path));
}

SavedResults parse_results(std::span<const std::byte> file) {
  ByteReader r(unframe(kResultsMagic, kFormat, file));
  SavedResults s;
  s.fingerprint = r.get_string();
  s.first = r.get<std::int32_t>();
  s.last = r.get<std::int32_t>();
  const int n = r.get<std::int32_t>();
  if (s.first < 0 || s.last < s.first) throw std::runtime_error("bad replica range in the header");
  if (n != s.last - s.first || n < 0) throw std::runtime_error("replica count mismatch");
  // Every replica takes well over 64 bytes: a count beyond that is a lie, refused before any
  // allocation.
  if (static_cast<std::size_t>(n) > file.size() / 64)
    throw std::runtime_error("replica count larger than the file holds");
  // A folder may come from elsewhere (docs/bad-input.md): each replica's own index must be one
  // of the header's range, each once, so that merge and report never count a replica twice or
  // attribute it to another shard. (With n == last - first, unique and in range is all present.)
  std::vector<bool> seen(static_cast<std::size_t>(n), false);
  for (int i = 0; i < n; ++i) {
    s.results.push_back(read_result(r));
    const int idx = s.results.back().index;
    if (idx < s.first || idx >= s.last)
      throw std::runtime_error("replica index " + std::to_string(idx) + " outside the header's " +
                               std::to_string(s.first) + ":" + std::to_string(s.last));
    if (seen[static_cast<std::size_t>(idx - s.first)])
      throw std::runtime_error("replica index " + std::to_string(idx) + " appears twice");
    seen[static_cast<std::size_t>(idx - s.first)] = true;
  }
  if (!r.done()) throw std::runtime_error("trailing data");
  return s;
}

}  // namespace roughgas
