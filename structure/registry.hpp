#pragma once
// The observable registry: one row per structure/dynamics observable a scene can switch on
// under [observe]. A row names its scene key, what it needs from the engine, the accumulator
// that holds it (structure/observables.hpp, StructureData), what it adds to summary.json, its
// report table or figure and its docs line; the scene key table (scene/keys.cpp), the replica
// (ensemble/replica.cpp: engine hooks, extra stops), the analysis (analysis/structure_summary.cpp)
// and docs/physics.md's table (observables_markdown(), kept current by a test) all walk it.
// Adding an observable: one enumerator, one row, one accumulator file (docs/recipes.md).
#include <array>
#include <cstddef>
#include <string>
#include <string_view>

namespace roughgas::structure {

enum class Observable : unsigned {
  structure,              // g(r), S(k), number fluctuations, contact clusters
  velocity_correlations,  // equal-time velocity and spin correlations in space
  autocorrelation,        // velocity and spin autocorrelation in time
  collisions,             // pre-collision normal relative velocity
  msd,                    // mean squared displacement and self-diffusion
  count_
};
inline constexpr std::size_t kObservableCount = static_cast<std::size_t>(Observable::count_);

// Which observables are on; the one on/off switch, from the scene to the accumulators.
struct ObservableSet {
  unsigned bits = 0;
  constexpr bool has(Observable o) const { return (bits >> static_cast<unsigned>(o) & 1u) != 0; }
  constexpr ObservableSet with(Observable o, bool on = true) const {
    const unsigned b = 1u << static_cast<unsigned>(o);
    return ObservableSet{on ? bits | b : bits & ~b};
  }
  constexpr void set(Observable o, bool on) { *this = with(o, on); }
  constexpr bool any() const { return bits != 0; }
  friend constexpr bool operator==(ObservableSet, ObservableSet) = default;
};

// What an observable needs from the engine and the replica (bits of ObservableSpec::needs).
namespace need {
inline constexpr unsigned snapshots = 1u;      // full state at every sampling instant
inline constexpr unsigned collision_log = 2u;  // engine::CollisionLog attached (u_n of each)
inline constexpr unsigned unwrapped = 4u;      // periodic images tracked (Snapshot::ux, uy)
inline constexpr unsigned extra_stops = 8u;    // stops between sampling instants (next_stop)
}  // namespace need

struct ObservableSpec {
  Observable id;
  std::string_view key;          // the scene switch (boolean under [observe], default false)
  unsigned needs = 0;            // need:: bits
  std::string_view accumulator;  // the class in StructureData that holds it, and its file
  std::string_view summary;      // what summary.json gets: observables and curves
  std::string_view method;       // how values and errors are made
  std::string_view figure;       // where the report shows it
  std::string_view meaning;      // one line: the scene key's meaning (scene/keys.cpp)
  std::string_view aliases;      // for the scene parser's suggestions
  // Whether scene writers (scene_to_toml, scene_to_json, the fingerprint) list the switch when
  // it is off. The switches older than the registry are listed; a new one is written only when
  // on, so the resolved scene, its fingerprint and every output of a scene without it keep
  // their bytes.
  bool written_when_off = false;
};

inline constexpr std::array<ObservableSpec, kObservableCount> kObservables = {{
    {Observable::structure, "observe.structure", need::snapshots,
     "PairCorrelation, StructureFactor, NumberFluctuations, ContactClusters "
     "(structure/pair_correlation.hpp, structure_factor.hpp, number_fluctuations.hpp, "
     "contact_clusters.hpp)",
     "g_contact, S_k_min, number_fluctuations_largest, cluster_mean_size, "
     "cluster_largest_fraction, collision_excess_g, collision_excess_velocity; curves g_r, S_k, "
     "number_fluctuations, cluster_sizes",
     "per snapshot; replica spread and snapshot spread, the larger",
     "report: structure table, fig_structure panels",
     "pair correlation g(r), structure factor S(k), number fluctuations, contact clusters",
     "rdf gr sk clusters", true},
    {Observable::velocity_correlations, "observe.velocity_correlations", need::snapshots,
     "VelocityCorrelations (structure/velocity_correlations.hpp)",
     "C_L_contact, C_T_contact, C_omega_contact; curves C_L, C_T, C_omega",
     "per snapshot; replica spread and snapshot spread, the larger",
     "report: structure table, fig_structure panels",
     "equal-time spatial correlations of velocity and spin", "correlations vcorr", true},
    {Observable::autocorrelation, "observe.autocorrelation", need::snapshots | need::extra_stops,
     "Autocorrelation (structure/autocorrelation.hpp)",
     "vacf_0, vacf_decay_rate, spin_decorrelation_time; curves vacf, spin_acf",
     "windows at lags of the mean free time; replica spread",
     "report: structure table, fig_structure panels",
     "velocity and spin autocorrelation functions in time", "vacf acf", true},
    {Observable::collisions, "observe.collisions", need::collision_log,
     "CollisionStatistics (structure/collision_statistics.hpp)",
     "un_mean, un_mean_ratio, un2_ratio; curve un_distribution",
     "per interval between snapshots; pooled histogram, Poisson errors",
     "report: structure table, fig_structure panels",
     "distribution of the pre-collision normal relative velocity", "precollision impacts", true},
    {Observable::msd, "observe.msd", need::snapshots | need::extra_stops | need::unwrapped,
     "MeanSquaredDisplacement (structure/msd.hpp)",
     "msd_ballistic_ratio, D_self, D_self_ratio; curve msd",
     "windows at lags of the mean free time; D from the slope of MSD(t) = 4 D t over "
     "[16, 64] mean free times per replica, error from the replica spread",
     "report: structure table, fig_structure panels",
     "mean squared displacement MSD(t) of unwrapped positions and the self-diffusion "
     "coefficient D (Einstein, MSD = 4 D t)",
     "diffusion msd_t self_diffusion"},
}};

constexpr const ObservableSpec& spec_of(Observable o) {
  return kObservables[static_cast<std::size_t>(o)];
}
// The registry's rows are in enumerator order (spec_of indexes by it).
constexpr bool registry_in_order() {
  for (std::size_t k = 0; k < kObservableCount; ++k)
    if (static_cast<std::size_t>(kObservables[k].id) != k) return false;
  return true;
}
static_assert(registry_in_order());

// Union of the needs of the observables in `on`.
constexpr unsigned needs_of(ObservableSet on) {
  unsigned n = 0;
  for (const auto& o : kObservables)
    if (on.has(o.id)) n |= o.needs;
  return n;
}

// The docs table of observables (docs/physics.md holds it verbatim; a test checks).
std::string observables_markdown();

}  // namespace roughgas::structure
