#pragma once
// One replica: an exact event-driven simulation of rough inelastic disks in a periodic box
// (Model::dimension = 3: rough spheres in a periodic cube).
// No threads, no files, no globals; one counter-based random stream keyed by (seed, stream).
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <stdexcept>
#include <vector>

#include "engine/model.hpp"

namespace roughgas::engine {

struct Configuration;  // engine/initial_state.hpp

struct Counters {
  std::uint64_t collisions = 0;     // collision events (each involves two particles)
  std::uint64_t tc_collisions = 0;  // of which made elastic in the normal direction by TC
  std::uint64_t cell_crossings = 0;
  std::uint64_t kicks = 0;  // driving instants processed (rotational + translational)
  double dissipated = 0.0;  // total energy lost in collisions (units of T0, >= 0)
  double injected = 0.0;    // total energy put in by kicks (units of T0)
  // Exact time integrals since t = 0 of the kinetic energies (units of T0 x time): between
  // events they are constant, so the loop adds E dt at each collision and kick. The mean of
  // T_tr over [t1, t2] is (E_tr_dt(t2) - E_tr_dt(t1)) / (N (t2 - t1)); of T_rot, 2 E_rot_dt / N.
  double E_tr_dt = 0.0, E_rot_dt = 0.0;
};

enum class AdvanceStatus {
  reached_time,     // all events before t_end processed; time() == t_end
  collision_limit,  // stopped right after the collision that reached the limit
  collapse,         // inelastic-collapse guard fired; state is valid, time() < t_end
  work_limit,       // stopped between two events after the work limit (see advance)
};

// Positions, velocities and spins all at one instant (the simulation's time()).
struct Snapshot {
  int dimension = 2;  // 3: z and vz filled, omega holds 3 components per sphere
  double time = 0.0;
  double box = 0.0;
  std::vector<double> x, y, vx, vy, omega;
  std::vector<double> z, vz;  // dimension 3 only
  // id[k]: the stable id of entry k, the same disk for the whole run whatever the engine's
  // renumbering by cell (ids are the order right after the start).
  std::vector<std::int32_t> id;
  // Unwrapped positions (continuous across the periodic edges), only while the simulation
  // tracks images (Simulation::track_images); empty otherwise.
  std::vector<double> ux, uy;
};

// The pre-collision normal relative velocity u_n = -(v_1 - v_2).n > 0 of every collision, while
// a log is attached (Simulation::log_collisions; off: one null-pointer test per collision).
// The caller sizes `counts` and sets `bin_width`; bin k holds u_n in [k w, (k + 1) w).
struct CollisionLog {
  double bin_width = 0;
  std::vector<std::uint64_t> counts;
  std::uint64_t overflow = 0;  // u_n beyond the last bin
  std::uint64_t n = 0;         // collisions logged
  double sum = 0, sum2 = 0;    // of u_n and u_n^2
};

// Engine internals for benchmarks and tests (added; not needed by ordinary users).
struct EngineStats {
  std::uint64_t events = 0;              // events processed (collisions, crossings, stale)
  std::uint64_t stale_events = 0;        // events invalidated by the partner's collision counter
  std::uint64_t superseded_entries = 0;  // calendar entries skipped (re-predicted since;
                                         // diagnostic, not kept in checkpoints)
  std::uint64_t rebases = 0;             // clock re-basings
  std::uint64_t renumbers = 0;           // particle renumberings by cell (particle order changes!)
  std::uint64_t cells = 0;               // cells in the grid
  std::size_t state_bytes = 0;           // memory of all engine arrays (capacity) + the Impl object
  double E_tr = 0, E_rot = 0;            // the loop's running kinetic energies (units of T0)
};

// Memory one Simulation of this model needs, from the model alone, before anything is
// allocated (validated models only); within some 10 % of the measured peak RSS.
struct MemoryEstimate {
  std::size_t resident = 0;    // its arrays, cell grid, calendar and sampling copies
  std::size_t transient = 0;   // extra at a re-basing (events; renumbering at large N)
  std::size_t checkpoint = 0;  // bytes of one save()
  std::size_t peak() const { return resident + transient; }
};
MemoryEstimate estimate_memory(const Model& model);
// estimate_memory(model).peak(): what one running replica needs at its peak.
std::size_t estimated_state_bytes(const Model& model);

// Units of work (see Simulation::advance) that take a few milliseconds at any N: what a
// caller that checks a stop flag passes as work_limit.
inline constexpr std::uint64_t kWorkChunk = 1u << 18;

// Thrown by the Simulation constructor when its stop flag became true while the initial state
// was being prepared (placement takes a minute at N = 10^6, nu = 0.5). Nothing is left behind:
// constructing again starts over and gives the same state.
struct Stopped : std::runtime_error {
  Stopped() : std::runtime_error("stopped while preparing the initial state") {}
};

class Simulation {
 public:
  // stop: checked every few thousand placement tries (see Stopped); nullptr: never.
  // start: a given initial configuration (engine/initial_state.hpp), 2D only; nullptr: placed.
  Simulation(const Model& model, std::uint64_t seed, std::uint64_t stream,
             const std::atomic<bool>* stop = nullptr, const Configuration* start = nullptr);
  ~Simulation();
  Simulation(Simulation&&) noexcept;
  Simulation& operator=(Simulation&&) noexcept;

  // Process events in time order up to t_end, or until counters().collisions reaches
  // collision_limit, whichever comes first. work_limit bounds the work of one call, so a
  // caller can check for a stop request even when no collision happens (kicks, crossings):
  // each calendar entry counts 1 and each kick N (the particles it touches), and the call
  // returns work_limit between two events once more than work_limit units are done. Such a
  // stop leaves the state exactly as if the run had been split there: calling advance again
  // with the same t_end and collision_limit continues bit-identically (also after save/load).
  AdvanceStatus advance(double t_end, std::uint64_t collision_limit = UINT64_MAX,
                        std::uint64_t work_limit = UINT64_MAX);

  double time() const;  // absolute time (re-basing is internal)
  const Counters& counters() const;
  const Model& model() const;

  // Velocities and spins do not change in free flight, so these are exact at time().
  // vx()/vy() copy out of the engine's particle records on each call (O(N), meant for
  // sampling instants; not safe to call concurrently on one Simulation); each span stays valid
  // until the next call of the same accessor or the next advance().
  std::span<const double> vx() const;
  std::span<const double> vy() const;
  std::span<const double> vz() const;  // dimension 3 (empty in 2D)
  int dimension() const;               // the model's: 2 or 3
  // Empty when the model has no rotation; in 3D three components per sphere, omega[3 k + c].
  std::span<const double> omega() const;
  double T_tr() const;            // M <v_x^2> = E_tr / N (3D: 2 E_tr / 3 N)
  double T_rot() const;           // q M a^2 <omega^2> = 2 E_rot / N (3D: I <|omega|^2> / 3)
  double kinetic_energy() const;  // E_tr + E_rot (units of T0)

  // Copy of the full state extrapolated to time(); does not change the simulation.
  void snapshot(Snapshot& out) const;
  // The same snapshot as the last act of the run: frees the calendar, the cell lists and the
  // scratch arrays first and moves the spins into out, so the peak memory is not the state
  // plus its copy. Afterwards only time(), counters(), model() and stats() may be called.
  void final_snapshot(Snapshot& out);
  // Attaches a log of pre-collision normal velocities (not owned; nullptr detaches). Not part
  // of the state: a checkpoint neither saves nor restores it, and the trajectory is unchanged.
  void log_collisions(CollisionLog* log);
  // Starts tracking periodic images, so snapshots carry unwrapped positions (Snapshot::ux, uy)
  // from this instant on. Part of the state (checkpoints keep it); never turned off. Costs
  // one test per box-edge crossing when off, an 8-byte counter pair per particle when on.
  void track_images();
  bool tracks_images() const;
  // Smallest pair gap |r_ij| - 2a at time() (O(N) with the cell grid); for tests.
  double min_gap() const;

  // Checkpoint: the exact internal state; restoring continues bit-identically.
  void save(std::vector<std::byte>& out) const;
  static Simulation load(std::span<const std::byte> in);  // throws std::runtime_error if corrupt

  // Note: at large N the engine renumbers particles by cell from time to time, so the i-th
  // entry of vx()/snapshot() is not the same disk for the whole run (ensembles are unaffected).
  EngineStats stats() const;

  struct Impl;

 private:
  explicit Simulation(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace roughgas::engine
