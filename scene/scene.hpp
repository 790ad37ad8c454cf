#pragma once
// A validated scene: the physical model plus how to run and what to observe.
// Produced by parse_scene_file (scene/parse.hpp) from a TOML file or by scene_from_json
// (scene/json.hpp); consumed by the ensemble runner. Its keys: scene/keys.hpp.
#include <cstdint>
#include <string>
#include <vector>

#include "engine/model.hpp"

namespace roughgas {

struct RunParams {
  int replicas = 16;
  std::uint64_t seed = 1;
  double equilibrate = 200.0;  // collisions per particle discarded as transient
  double sample = 1000.0;      // collisions per particle sampled
  int samples = 200;           // sampling instants over the sampled span
};

struct ObserveParams {
  bool hist_omega = true;  // histogram of omega_z / sigma_omega
  bool hist_v = true;      // histogram of v_x, v_y / sigma_v (both components pooled)
  int bins = 200;
  double range = 8.0;    // histograms span [-range, range] in units of the snapshot's sigma
  bool snapshot = true;  // keep the final configuration of replica 0 (Fig. 1)
  int bootstrap = 1999;  // resamples over replicas for the fitted exponents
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
};

// Same model, run and observe settings (name and source_path are not compared): every key of
// the key table has the same value and every table the same presence.
bool same_scene(const Scene& a, const Scene& b);

namespace app {
using roughgas::same_scene;
}  // namespace app

}  // namespace roughgas
