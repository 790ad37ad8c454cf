#pragma once
// `roughgas theory SCENE --vary ...`: the mean-field theory at every point of a grid, as a
// table for theory curves (DIR/theory.csv and DIR/theory.json, docs/contracts.md).
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "analysis/summary.hpp"

namespace roughgas::reports {

struct TheoryPoint {
  std::vector<std::pair<std::string, std::string>> values;  // the varied keys, as given
  analysis::Theory theory;
};
struct TheoryTable {
  std::string scene_name, scene_path;
  std::uint64_t seed = 0;
  std::vector<std::vector<std::string>> vary;  // the axes' keys, as sweep.json's "vary"
  std::vector<TheoryPoint> points;
};

// One row per point: the varied keys, the steady state (T_tr, T_rot, R, collision_rate, or
// empty where none exists), the homogeneous cooling state (R_cooling, tau_cooling) and the
// coefficients, every number to 17 significant digits, after the `#` provenance line.
std::string theory_csv(const TheoryTable& table);
// {"version", "scene", "vary", "points": [{"point": {KEY: VALUE}, "theory": as `roughgas
// theory` prints it}]}.
nlohmann::json theory_table_json(const TheoryTable& table);
// DIR/theory.csv, then DIR/theory.json.
void write_theory_table(const std::string& dir, const TheoryTable& table);

}  // namespace roughgas::reports
