#include "ensemble/memory.hpp"

#include <sys/resource.h>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "engine/simulation.hpp"
#include "ensemble/replica.hpp"
#include "scene/input_error.hpp"

namespace roughgas {
namespace {

// "12.3 GiB" for a byte count.
std::string human(std::uint64_t bytes) {
  static constexpr const char* kUnits[] = {"B", "KiB", "MiB", "GiB", "TiB", "PiB"};
  double v = static_cast<double>(bytes);
  int u = 0;
  while (v >= 1024.0 && u < 5) v /= 1024.0, ++u;
  char buf[32];
  std::snprintf(buf, sizeof buf, u == 0 ? "%.0f %s" : "%.1f %s", v, kUnits[u]);
  return buf;
}

// A "Key:   123 kB" line of a /proc file, in bytes.
std::optional<std::uint64_t> proc_kb(const char* path, const std::string& key) {
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind(key + ":", 0) != 0) continue;
    std::istringstream is(line.substr(key.size() + 1));
    std::uint64_t kb = 0;
    if (is >> kb) return kb * 1024;
  }
  return std::nullopt;
}

std::optional<std::uint64_t> file_number(const std::string& path) {
  std::ifstream in(path);
  std::string word;
  if (!(in >> word) || word == "max") return std::nullopt;
  try {
    return std::stoull(word);
  } catch (const std::exception&) {
    return std::nullopt;
  }
}

// The cgroup v2 folder of this process (/proc/self/cgroup "0::/path").
std::string cgroup_dir() {
  std::ifstream in("/proc/self/cgroup");
  std::string line;
  while (std::getline(in, line))
    if (line.rfind("0::", 0) == 0) return "/sys/fs/cgroup" + line.substr(3);
  return "/sys/fs/cgroup";
}

std::uint64_t histogram_bytes(const Scene& s) {
  const int n =
      (s.observe.hist_omega && s.model.has_rotation() ? 1 : 0) + (s.observe.hist_v ? 1 : 0);
  return static_cast<std::uint64_t>(n) *
         (static_cast<std::uint64_t>(s.observe.bins) * sizeof(std::uint64_t) + 256);
}

std::uint64_t series_bytes(const Scene& s) {
  // push_back doubles the capacity: up to twice the samples.
  return 2ull * static_cast<std::uint64_t>(s.run.samples) * sizeof(SeriesPoint) + 1024;
}

// One replica's trajectory frames (structure/trajectory.hpp): per frame its id and x, y, vx,
// vy, omega in single precision, and the frame's own bookkeeping.
std::uint64_t trajectory_bytes(const Scene& s) {
  if (!s.observe.trajectory) return 0;
  const auto n = static_cast<std::uint64_t>(s.model.N);
  const std::uint64_t per_frame =
      n * (sizeof(std::int32_t) + (s.model.has_rotation() ? 5 : 4) * sizeof(float)) + 256;
  return static_cast<std::uint64_t>(s.observe.trajectory->frames) * per_frame;
}

}  // namespace

EnsembleMemory estimate_ensemble_memory(const Scene& scene, int concurrent, int replicas) {
  const engine::MemoryEstimate e = engine::estimate_memory(scene.model);
  EnsembleMemory m;
  const std::uint64_t result = histogram_bytes(scene) + series_bytes(scene) + sizeof(ReplicaResult);
  std::uint64_t engine = std::max<std::uint64_t>(e.peak(), e.resident + 2 * e.checkpoint);
  const auto n = static_cast<std::uint64_t>(scene.model.N);
  // Unwrapped positions (structure/registry.hpp, need::unwrapped): the engine's image counts
  // (and twice that in checkpoints), the snapshot's ux, uy and a window's reference positions.
  if (structure::needs_of(scene.observe.observables) & structure::need::unwrapped)
    engine += n * (6 * sizeof(std::int32_t) + 4 * sizeof(double));
  m.per_replica = engine + result;
  m.results = static_cast<std::uint64_t>(std::max(replicas, 0)) * result +
              (scene.observe.snapshot ? 5 * n * sizeof(double) : 0);
  m.total = static_cast<std::uint64_t>(std::max(concurrent, 1)) * m.per_replica + m.results;
  // Trajectories: the replicas that write one, each running (at most `concurrent` at once)
  // and then kept with its result until the report.
  if (const std::uint64_t t = trajectory_bytes(scene)) {
    const auto writers = static_cast<std::uint64_t>(
        std::min(std::max(replicas, 0), scene.observe.trajectory->replicas));
    const auto running = std::min<std::uint64_t>(writers, std::max(concurrent, 1));
    m.trajectory = (writers + running) * t;
    m.total += m.trajectory;
  }
  return m;
}

std::optional<AvailableMemory> available_memory() {
  std::optional<AvailableMemory> best;
  const auto consider = [&](std::optional<std::uint64_t> bytes, std::string source) {
    if (bytes && (!best || *bytes < best->bytes)) best = AvailableMemory{*bytes, std::move(source)};
  };
  consider(proc_kb("/proc/meminfo", "MemAvailable"), "MemAvailable in /proc/meminfo");
  const std::string cg = cgroup_dir();
  if (const auto max = file_number(cg + "/memory.max")) {
    const std::uint64_t used = file_number(cg + "/memory.current").value_or(0);
    consider(*max > used ? *max - used : 0, "the cgroup's memory.max less memory.current");
  }
  rlimit rl{};
  if (getrlimit(RLIMIT_AS, &rl) == 0 && rl.rlim_cur != RLIM_INFINITY) {
    const std::uint64_t used = proc_kb("/proc/self/status", "VmSize").value_or(0);
    const std::uint64_t lim = rl.rlim_cur;
    consider(lim > used ? lim - used : 0, "RLIMIT_AS (ulimit -v) less the address space in use");
  }
  return best;
}

void check_memory(const Scene& scene, int concurrent, int replicas,
                  const AvailableMemory& available) {
  const EnsembleMemory need = estimate_ensemble_memory(scene, concurrent, replicas);
  if (need.total <= available.bytes) return;
  const int at_once = std::max(concurrent, 1);
  if (need.trajectory * 2 > need.total) {
    const auto& t = *scene.observe.trajectory;
    throw InputError("observe.trajectory.frames = " + std::to_string(t.frames) + " at system.N = " +
                     std::to_string(scene.model.N) + " needs about " + std::to_string(need.total) +
                     " bytes (" + human(need.total) + ") of memory, " + human(need.trajectory) +
                     " of it trajectory frames, but only " + std::to_string(available.bytes) +
                     " bytes (" + human(available.bytes) + ") are available (" + available.source +
                     "): lower observe.trajectory.frames, observe.trajectory.replicas or "
                     "system.N");
  }
  throw InputError("system.N = " + std::to_string(scene.model.N) + " needs about " +
                   std::to_string(need.total) + " bytes (" + human(need.total) + ") of memory, " +
                   std::to_string(at_once) + (at_once == 1 ? " replica" : " replicas") +
                   " at once at " + human(need.per_replica) + " each plus " + human(need.results) +
                   " of results, but only " + std::to_string(available.bytes) + " bytes (" +
                   human(available.bytes) + ") are available (" + available.source +
                   "): lower system.N" +
                   (at_once > 1 ? " or run fewer replicas at once (--threads)" : ""));
}

void check_memory(const Scene& scene, int concurrent, int replicas) {
  if (const auto available = available_memory())
    check_memory(scene, concurrent, replicas, *available);
}

}  // namespace roughgas
