#pragma once
// Everything the structure module measures in one replica, each part present only when the
// scene asks for it (the registry's switches, structure/registry.hpp, and
// [observe.trajectory]); an observable that is not asked for is absent and costs nothing.
// ensemble/replica.cpp feeds it: add_snapshot at every sampling instant, at_stop at the extra
// instants next_stop() asks for (autocorrelation lags, trajectory frames).
#include <algorithm>
#include <limits>
#include <optional>

#include "engine/simulation.hpp"
#include "structure/autocorrelation.hpp"
#include "structure/collision_statistics.hpp"
#include "structure/contact_clusters.hpp"
#include "structure/msd.hpp"
#include "structure/number_fluctuations.hpp"
#include "structure/pair_correlation.hpp"
#include "structure/registry.hpp"
#include "structure/structure_factor.hpp"
#include "structure/trajectory.hpp"
#include "structure/velocity_correlations.hpp"

namespace roughgas {
class ByteWriter;
class ByteReader;
}  // namespace roughgas

namespace roughgas::structure {

struct Requests {
  ObservableSet on;               // the registry's switches (structure/registry.hpp)
  int trajectory_frames = 0;      // 0: no trajectory for this replica
  double trajectory_every = 1.0;  // collisions per particle between frames
  int dimension = 2;              // 3: observe.structure holds g(r) only
  bool any() const { return on.any() || trajectory_frames > 0; }
};

struct StructureData {
  std::optional<PairCorrelation> g;
  std::optional<StructureFactor> S;
  std::optional<NumberFluctuations> nf;
  std::optional<ContactClusters> clusters;
  std::optional<VelocityCorrelations> vcorr;
  std::optional<Autocorrelation> acf;
  std::optional<CollisionStatistics> coll;
  std::optional<MeanSquaredDisplacement> msd;
  std::optional<TrajectoryRecorder> trajectory;

  bool empty() const {
    return !g && !S && !nf && !clusters && !vcorr && !acf && !coll && !msd && !trajectory;
  }
  // Which registry observables this holds.
  ObservableSet on() const {
    return ObservableSet{}
        .with(Observable::structure, g.has_value())
        .with(Observable::velocity_correlations, vcorr.has_value())
        .with(Observable::autocorrelation, acf.has_value())
        .with(Observable::collisions, coll.has_value())
        .with(Observable::msd, msd.has_value());
  }
  // At the first sampling instant: what was asked, with the collision rate per particle and
  // T_tr measured so far (they set the autocorrelation lags, the frame interval and the u_n
  // bins). L: the box side.
  void start(const Requests& q, double L, double rate, double T_tr, double t0);
  bool wants_snapshot() const { return trajectory || (needs_of(on()) & need::snapshots); }
  void add_snapshot(const engine::Snapshot& s);  // a sampling instant
  double next_stop() const {
    const double inf = std::numeric_limits<double>::infinity();
    return std::min({acf ? acf->next_time() : inf, msd ? msd->next_time() : inf,
                     trajectory ? trajectory->next_time() : inf});
  }
  void at_stop(const engine::Snapshot& s);  // at next_stop()
  void finish();                            // end of the run: drops unfinished windows
};

void write(ByteWriter& w, const StructureData& d);
StructureData read_structure(ByteReader& r);

}  // namespace roughgas::structure
