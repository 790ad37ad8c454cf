#pragma once
// One replica from start to result: equilibrate, sample at fixed time intervals placed between
// driving kicks, accumulate. Resumable: a ReplicaRun can stop within a few milliseconds of work and
// be saved, and a restored one continues bit-identically.
#include <atomic>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "engine/simulation.hpp"
#include "scene/scene.hpp"
#include "stats/histogram.hpp"
#include "stats/moments.hpp"

namespace roughgas {

class ByteWriter;
class ByteReader;

// One sampling instant. Energies and counts are cumulative since t = 0.
struct SeriesPoint {
  double t = 0, T_tr = 0, T_rot = 0;
  double collisions = 0, tc_collisions = 0;
  double injected = 0, dissipated = 0;
};

// The snapshots of one stretch of consecutive sampling intervals (see
// ReplicaResult::shape_blocks): the units of time-correlated resampling of shape observables.
struct ShapeBlock {
  stats::Moments omega_scaled, v_scaled;
  std::optional<stats::Histogram> h_omega, h_v;
};

// Snapshots are split into this many consecutive time blocks (fewer when there are fewer
// than 2 snapshots per block).
inline constexpr int kShapeBlocks = 8;
// Blocks for `samples` snapshots: min(kShapeBlocks, samples / 2), at least 1.
int shape_block_count(int samples);

struct ReplicaResult {
  int index = 0;
  std::string status = "ok";  // "ok", or what stopped it (collapse guard, exception)
  double cpu_s = 0;
  std::uint64_t collisions_total = 0;  // including equilibration
  // Over the sampled span:
  double t_begin = 0, t_end = 0, sample_interval = 0;
  std::uint64_t collisions = 0, tc_collisions = 0;
  double injected = 0, dissipated = 0;    // energy (units of T0) over the span
  stats::Moments T_tr, T_rot;             // over sampling instants
  stats::Moments omega_scaled, v_scaled;  // (x - <x>)/sigma of each snapshot, all particles
  std::optional<stats::Histogram> h_omega, h_v;
  // The same snapshots in shape_block_count(samples) consecutive time blocks (snapshot k of S
  // in block k * B / S); their sums are the totals above.
  std::vector<ShapeBlock> shape_blocks;
  std::vector<SeriesPoint> series;
  engine::Snapshot final_state;  // replica 0 only, when the scene asks for a snapshot

  bool ok() const { return status == "ok"; }
  // Collisions per particle per unit time; each collision counts for both partners.
  double collision_rate(int N) const;
  double R() const { return T_rot.mean() / T_tr.mean(); }
};

void write_result(ByteWriter& w, const ReplicaResult& r);
ReplicaResult read_result(ByteReader& r);

// A replica in progress.
class ReplicaRun {
 public:
  // stop: the preparation of the initial state ends with engine::Stopped when it is raised.
  ReplicaRun(const Scene& scene, int index, const std::atomic<bool>* stop = nullptr);
  // Runs until done or until *stop becomes true (checked every few milliseconds of work, also
  // inside a sampling interval). Returns true when finished.
  bool run(const std::atomic<bool>* stop, std::atomic<std::uint64_t>* collisions_progress);
  bool finished() const { return phase_ == Phase::done; }
  ReplicaResult& result() { return result_; }

  void save(ByteWriter& w) const;
  static ReplicaRun load(const Scene& scene, ByteReader& r);

 private:
  enum class Phase : std::uint8_t { equilibrate, sample, done };
  ReplicaRun(const Scene& scene, engine::Simulation sim, int index);
  // False when `stopped` turned true first (nothing changed; plan again on resume).
  bool plan_sampling(const std::function<bool()>& stopped);
  void take_sample();
  void finish();

  const Scene* scene_;
  engine::Simulation sim_;
  ReplicaResult result_;
  Phase phase_ = Phase::equilibrate;
  int samples_done_ = 0;
  double t0_ = 0, dt_ = 0;
  std::uint64_t equilibrate_collisions_ = 0;
  engine::Counters start_;  // counters at the first sampling instant
  double cpu_used_ = 0;
};

}  // namespace roughgas
