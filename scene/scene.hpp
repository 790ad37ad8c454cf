#pragma once
// A validated scene: the physical model plus how to run and what to observe.
// Produced by parse_scene_file (scene/parse.hpp) from a TOML file or by scene_from_json
// (scene/json.hpp); consumed by the ensemble runner. Its keys: scene/keys.hpp.
#include <cmath>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "engine/model.hpp"
#include "structure/registry.hpp"

namespace roughgas::engine {
struct Configuration;  // engine/initial_state.hpp
}

namespace roughgas {

// A target error for one observable of summary.json: "alpha_omega=0.06" (absolute) or
// "T_tr=0.5%" (relative to the value).
struct Target {
  std::string key;
  double error = 0;  // as written: absolute, or in percent of the value when relative
  bool relative = false;
  double absolute(double value) const { return relative ? error / 100 * std::abs(value) : error; }
  bool operator==(const Target&) const = default;
};

// Where within the driving's kick interval the snapshots (histograms, kurtoses, fits) are
// taken: "time" spreads them uniformly over the kick phase, so they are time averages.
enum class SnapshotPhase { time, after_kick, before_kick, mid };

// [observe.trajectory]: a multi-frame extended XYZ file of the first `replicas` replicas.
struct TrajectoryParams {
  double every = 1.0;  // collisions per particle between frames
  int frames = 100;
  int replicas = 1;
  bool operator==(const TrajectoryParams&) const = default;
};

struct RunParams {
  int replicas = 16;
  std::uint64_t seed = 1;
  double equilibrate = 200.0;  // collisions per particle discarded as transient
  double sample = 1000.0;      // collisions per particle sampled
  int samples = 200;           // sampling instants over the sampled span
  // Grow the ensemble in batches until every target error is met (run.target), at most to
  // max_replicas replicas.
  std::vector<Target> target;
  int max_replicas = 256;
};

struct ObserveParams {
  bool hist_omega = true;  // histogram of omega_z / sigma_omega
  bool hist_v = true;      // histogram of v_x, v_y / sigma_v (both components pooled)
  int bins = 200;
  double range = 8.0;    // histograms span [-range, range] in units of the snapshot's sigma
  bool snapshot = true;  // keep the final configuration of replica 0 (Fig. 1)
  int bootstrap = 1999;  // resamples over replicas for the fitted exponents
  SnapshotPhase phase = SnapshotPhase::time;
  bool particle_files = false;  // snapshot.xyz and fig1_snapshot.csv of replica 0
  // observe.structure, velocity_correlations, autocorrelation, collisions, msd: the
  // observable registry's switches (structure/registry.hpp), all off by default.
  structure::ObservableSet observables;
  std::optional<TrajectoryParams> trajectory;
};

struct Scene {
  engine::Model model;
  RunParams run;
  ObserveParams observe;
  std::string name;         // file stem, for reports
  std::string source_path;  // as given on the command line
  // Whether [initial] temperatures were given; otherwise the runner starts at the
  // mean-field steady state (or T = 1 where none exists).
  bool initial_given = false;
  // initial.configuration as an absolute path ("" = none) and its content, read and checked
  // when the scene is parsed from a file or a string (not from JSON: a report needs no start).
  std::string initial_configuration;
  std::shared_ptr<const engine::Configuration> configuration;
};

// Same model, run and observe settings (name and source_path are not compared): every key of
// the key table has the same value and every table the same presence.
bool same_scene(const Scene& a, const Scene& b);

namespace app {
using roughgas::same_scene;
}  // namespace app

}  // namespace roughgas
