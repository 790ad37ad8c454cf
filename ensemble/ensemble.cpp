#include "ensemble/ensemble.hpp"

#include <chrono>
#include <condition_variable>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <thread>

#include "serial/bytes.hpp"

namespace roughgas {

namespace {

constexpr std::string_view kCheckpointMagic = "roughgas-checkpoint";
constexpr std::string_view kResultsMagic = "roughgas-replicas";
constexpr std::uint32_t kFormat = 1;

using Clock = std::chrono::steady_clock;

struct Shared {
  std::mutex mu;
  std::condition_variable cv;
  std::map<int, ReplicaRun> parked;  // paused replicas, resumed first (lowest index first)
  int next_new = 0;                  // next replica never started
  int last = 0;
  std::vector<std::optional<ReplicaResult>> results;  // by index - first
  int first = 0;
  int done = 0, active = 0;
  std::atomic<bool> pause{false};
  std::vector<std::unique_ptr<std::atomic<std::uint64_t>>> progress;  // per replica
  std::exception_ptr error;
};

void write_checkpoint(const EnsembleOptions& o, Shared& s) {
  ByteWriter w;
  w.put_string(o.fingerprint);
  w.put<std::int32_t>(o.first);
  w.put<std::int32_t>(o.last);
  w.put<std::int32_t>(s.next_new);
  std::int32_t finished = 0;
  for (const auto& r : s.results) finished += r.has_value();
  w.put(finished);
  for (const auto& r : s.results)
    if (r) write_result(w, *r);
  w.put<std::int32_t>(static_cast<std::int32_t>(s.parked.size()));
  for (const auto& [idx, run] : s.parked) {
    w.put<std::int32_t>(idx);
    run.save(w);
  }
  write_file_atomic(o.checkpoint_path, frame(kCheckpointMagic, kFormat, w.bytes()));
}

void read_checkpoint(const std::string& path, const Scene& scene, const EnsembleOptions& o,
                     Shared& s) {
  const auto file = read_file_bytes(path);
  ByteReader r(unframe(kCheckpointMagic, kFormat, file));
  if (r.get_string() != o.fingerprint)
    throw std::runtime_error("checkpoint " + path + " belongs to another scene or seed");
  const int first = r.get<std::int32_t>(), last = r.get<std::int32_t>();
  if (first != o.first || last != o.last)
    throw std::runtime_error("checkpoint " + path + " covers replicas " + std::to_string(first) +
                             ":" + std::to_string(last) + ", not the requested range");
  s.next_new = r.get<std::int32_t>();
  const int finished = r.get<std::int32_t>();
  for (int i = 0; i < finished; ++i) {
    auto res = read_result(r);
    if (res.index < first || res.index >= last) throw std::runtime_error("bad replica index");
    s.results[res.index - first] = std::move(res);
    ++s.done;
  }
  const int parked = r.get<std::int32_t>();
  for (int i = 0; i < parked; ++i) {
    const int idx = r.get<std::int32_t>();
    if (idx < first || idx >= last) throw std::runtime_error("bad replica index");
    s.parked.emplace(idx, ReplicaRun::load(scene, r));
  }
  if (!r.done()) throw std::runtime_error("trailing data in checkpoint");
}

void worker(const Scene& scene, Shared& s) {
  for (;;) {
    std::optional<ReplicaRun> run;
    int idx = -1;
    {
      std::lock_guard lock(s.mu);
      if (s.pause || s.error) return;
      if (!s.parked.empty()) {
        auto it = s.parked.begin();
        idx = it->first;
        run.emplace(std::move(it->second));
        s.parked.erase(it);
      } else if (s.next_new < s.last) {
        idx = s.next_new++;
      } else {
        return;
      }
      ++s.active;
    }
    try {
      if (!run) run.emplace(scene, idx);
      const bool finished = run->run(&s.pause, s.progress[idx - s.first].get());
      std::lock_guard lock(s.mu);
      --s.active;
      if (finished) {
        s.results[idx - s.first] = std::move(run->result());
        ++s.done;
      } else {
        s.parked.emplace(idx, std::move(*run));
      }
    } catch (...) {
      // A replica that throws is recorded, not fatal for the others.
      std::lock_guard lock(s.mu);
      --s.active;
      ReplicaResult failed;
      failed.index = idx;
      try {
        throw;
      } catch (const std::exception& e) {
        failed.status = std::string("failed: ") + e.what();
      } catch (...) {
        failed.status = "failed: unknown exception";
      }
      s.results[idx - s.first] = std::move(failed);
      ++s.done;
    }
    s.cv.notify_all();
  }
}

}  // namespace

EnsembleRun run_ensemble(const Scene& scene, const EnsembleOptions& o,
                         const std::string& resume_from) {
  const auto t_start = Clock::now();
  Shared s;
  s.first = o.first;
  s.last = o.last;
  s.next_new = o.first;
  s.results.resize(o.last - o.first);
  for (int i = o.first; i < o.last; ++i)
    s.progress.push_back(std::make_unique<std::atomic<std::uint64_t>>(0));
  if (!resume_from.empty()) read_checkpoint(resume_from, scene, o, s);

  const int total = o.last - o.first;
  EnsembleRun out;
  auto last_checkpoint = Clock::now();
  auto last_progress = Clock::now();
  const auto report = [&] {
    if (!o.on_progress) return;
    Progress p;
    p.total = total;
    p.done = s.done;
    for (const auto& c : s.progress) p.collisions += c->load(std::memory_order_relaxed);
    p.elapsed_s = std::chrono::duration<double>(Clock::now() - t_start).count();
    o.on_progress(p);
  };

  while (s.done < total) {
    s.pause = false;
    std::vector<std::jthread> pool;
    const int n = std::max(1, std::min(o.threads, total - s.done));
    for (int i = 0; i < n; ++i) pool.emplace_back([&] { worker(scene, s); });
    bool want_checkpoint = false;
    {
      std::unique_lock lock(s.mu);
      for (;;) {
        s.cv.wait_for(lock, std::chrono::milliseconds(100));
        if (s.done == total) break;
        const auto now = Clock::now();
        if (o.interrupt && o.interrupt->load()) {
          out.interrupted = true;
          want_checkpoint = true;
        } else if (o.checkpoint_every_s > 0 &&
                   std::chrono::duration<double>(now - last_checkpoint).count() >=
                       o.checkpoint_every_s) {
          want_checkpoint = true;
        }
        if (want_checkpoint) {
          s.pause = true;
          break;
        }
        if (std::chrono::duration<double>(now - last_progress).count() >= o.progress_interval_s) {
          last_progress = now;
          lock.unlock();
          report();
          lock.lock();
        }
      }
    }
    pool.clear();  // joins
    if (want_checkpoint && s.done < total && !o.checkpoint_path.empty()) {
      write_checkpoint(o, s);
      last_checkpoint = Clock::now();
    }
    if (out.interrupted) break;
  }
  report();
  out.wall_s = std::chrono::duration<double>(Clock::now() - t_start).count();
  if (!out.interrupted) {
    out.results.reserve(total);
    for (auto& r : s.results) out.results.push_back(std::move(*r));
  }
  return out;
}

void save_results(const std::string& path, const std::string& fingerprint, int first, int last,
                  const std::vector<ReplicaResult>& results) {
  ByteWriter w;
  w.put_string(fingerprint);
  w.put<std::int32_t>(first);
  w.put<std::int32_t>(last);
  w.put<std::int32_t>(static_cast<std::int32_t>(results.size()));
  for (const auto& r : results) write_result(w, r);
  write_file_atomic(path, frame(kResultsMagic, kFormat, w.bytes()));
}

SavedResults load_results(const std::string& path) {
  const auto file = read_file_bytes(path);
  ByteReader r(unframe(kResultsMagic, kFormat, file));
  SavedResults s;
  s.fingerprint = r.get_string();
  s.first = r.get<std::int32_t>();
  s.last = r.get<std::int32_t>();
  const int n = r.get<std::int32_t>();
  if (n != s.last - s.first || n < 0) throw std::runtime_error("replica count mismatch");
  for (int i = 0; i < n; ++i) s.results.push_back(read_result(r));
  if (!r.done()) throw std::runtime_error("trailing data");
  return s;
}

}  // namespace roughgas
