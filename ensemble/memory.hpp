#pragma once
// Memory before a run: an estimate of what an ensemble needs at its peak, what the machine
// (or the process's limits) can give, and the check that refuses a run that cannot fit as bad
// input, before anything is allocated (otherwise every replica fails with std::bad_alloc).
#include <cstdint>
#include <optional>
#include <string>

#include "scene/scene.hpp"

namespace roughgas {

// Peak bytes of an ensemble of `scene` with `concurrent` replicas running at once (running or
// parked for a checkpoint) and `replicas` results kept: per running replica the engine
// (engine::estimate_memory: its peak, or its state plus two copies of its checkpoint while
// one is written), its histograms and series; per finished replica its histograms, series and
// snapshot.
struct EnsembleMemory {
  std::uint64_t per_replica = 0;  // one running replica
  std::uint64_t results = 0;      // all kept results
  std::uint64_t total = 0;        // concurrent * per_replica + results
  // Of total: [observe.trajectory]'s frames (each replica that writes one keeps them in
  // memory until the report writes its file), so a refusal can name the key that costs.
  std::uint64_t trajectory = 0;
};
EnsembleMemory estimate_ensemble_memory(const Scene& scene, int concurrent, int replicas);

// What this process can still allocate: the least of MemAvailable (/proc/meminfo), the
// cgroup's memory.max less memory.current, and RLIMIT_AS (when set) less the address space
// in use. Empty when none can be read.
struct AvailableMemory {
  std::uint64_t bytes = 0;
  std::string source;  // e.g. "MemAvailable in /proc/meminfo"
};
std::optional<AvailableMemory> available_memory();

// Throws InputError (one line: N, the bytes needed, the bytes available and where that figure
// comes from) when the estimate exceeds what is available; does nothing when nothing is known.
// concurrent = the replicas running at once, min(threads, replicas to run).
void check_memory(const Scene& scene, int concurrent, int replicas);
// The same against a given figure (for tests).
void check_memory(const Scene& scene, int concurrent, int replicas,
                  const AvailableMemory& available);

}  // namespace roughgas
