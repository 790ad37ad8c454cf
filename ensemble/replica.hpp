#pragma once
// One replica from start to result: equilibrate, then sample over S consecutive intervals
// [t0 + k dt, t0 + (k + 1) dt): the temperatures are exact time averages over each interval
// (from the engine's energy integrals), and one snapshot per interval (distributions, scaled
// moments) is taken at a phase set by observe.phase. Resumable: a ReplicaRun can stop within a
// few milliseconds of work and be saved, and a restored one continues bit-identically.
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
#include "structure/observables.hpp"

namespace roughgas {

class ByteWriter;
class ByteReader;

// One sampling interval, ending at t: T_tr and T_rot are exact time averages over it; energies
// and counts are cumulative since t = 0 at its end.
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

// Snapshots binned by their phase within the kick interval (driven scenes, observe.phase =
// "time"): the instantaneous temperatures and the scaled spins of each snapshot in the bin.
inline constexpr int kKickBins = 8;
struct KickBin {
  stats::Moments T_tr, T_rot, omega_scaled;
};

struct ReplicaResult {
  int index = 0;
  std::string status = "ok";  // "ok", or what stopped it (collapse guard, exception)
  double cpu_s = 0;
  // Wall seconds of building the initial state (placement, cells, first predictions); not
  // in replicas.bin or checkpoints (0 after a resume).
  double prepare_s = 0;
  std::uint64_t collisions_total = 0;  // including equilibration
  // Over the sampled span:
  double t_begin = 0, t_end = 0, sample_interval = 0;
  std::uint64_t collisions = 0, tc_collisions = 0;
  double injected = 0, dissipated = 0;    // energy (units of T0) over the span
  stats::Moments T_tr, T_rot;             // of the interval time averages
  stats::Moments omega_scaled, v_scaled;  // (x - <x>)/sigma of each snapshot, all particles
  std::optional<stats::Histogram> h_omega, h_v;
  // The same snapshots in shape_block_count(samples) consecutive time blocks (snapshot k of S
  // in block k * B / S); their sums are the totals above.
  std::vector<ShapeBlock> shape_blocks;
  // kKickBins bins of the kick phase (t f_dr mod 1) when driven with observe.phase = "time";
  // empty otherwise.
  std::vector<KickBin> kick_cycle;
  std::vector<SeriesPoint> series;
  engine::Snapshot final_state;  // replica 0 only, when the scene asks for a snapshot
  // The registry's observables ([observe] switches, structure/registry.hpp) and the
  // trajectory (structure/observables.hpp): empty unless asked for.
  structure::StructureData structure;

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
  // The sampling intervals, from the collision rate so far (or Enskog's at the present T_tr).
  void plan_sampling();
  double snapshot_time(int k) const;  // the snapshot instant in interval k
  double interval_begin(int k) const;
  double interval_end(int k) const;
  // Undriven and dissipative: the rate falls, so intervals are planned one by one.
  bool cooling() const;
  void plan_cooling_interval();  // the next interval, from the rates measured
  void take_snapshot();
  void feed_structure();  // the structure observables at a sampling instant
  void add_components_3d(KickBin* kick, ShapeBlock& block);
  void close_interval();
  void finish();
  void start_structure();  // at the first sampling instant, when the scene asks for any

  const Scene* scene_;
  engine::Simulation sim_;
  ReplicaResult result_;
  Phase phase_ = Phase::equilibrate;
  int samples_done_ = 0;  // intervals closed
  // Where the current interval stands: 0 before t0 (nothing sampled yet), 1 before its
  // snapshot, 2 after it (before the interval's end).
  std::uint8_t stage_ = 0;
  double t0_ = 0, dt_ = 0;
  double delta_ = 0;   // after_kick / before_kick: the snapshot's distance from the kick
  double period_ = 0;  // kick period (0: undriven)
  std::int64_t kick0_ = 0, kicks_per_interval_ = 0;  // phase modes: kick index of t0, per interval
  engine::Counters prev_;  // counters at the start of the current interval
  std::uint64_t equilibrate_collisions_ = 0;
  engine::Counters start_;  // counters at the first sampling instant
  double cpu_used_ = 0;
  engine::Snapshot snap_;  // scratch for the structure observables
};

}  // namespace roughgas
